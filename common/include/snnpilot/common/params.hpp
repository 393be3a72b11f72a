// Parameters declared once, with units and ranges.
//
// A module declares a ParamTable: every parameter's name, type, default, unit, range and one line of
// meaning. Raw values (from a pipeline XML, a config XML or `--param k=v`) are checked against it, and
// a bad value names its file, line, the parameter and the allowed range. Code then reads typed values
// from the resulting ParamSet; nothing else holds defaults.
//
// A list parameter (IntList, DoubleList, StringList) is written as comma-separated items, each trimmed of
// surrounding whitespace: `20, 10` is {20, 10}, and an empty value is the empty list. Every item is
// checked as a value of the element type against the spec's min/max (numbers) or choices (strings), and a
// bad item's error names its position (1-based) and text. A StringList keeps empty items (`a,,b` is {"a",
// "", "b"}) so that a caller can give them a meaning or refuse them; in a number list an empty item is
// not a number. An integer, alone or in a list, is decimal with an optional sign (`+5`, `-5`).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "snnpilot/common/error.hpp"

namespace snnpilot {

enum class ParamType { Bool, Int, Double, String, IntList, DoubleList, StringList };

const char* to_string(ParamType t);

/// The type of a list's items (Int for IntList, ...); a scalar type is its own.
ParamType element_type(ParamType t);

using ParamValue = std::variant<bool, std::int64_t, double, std::string, std::vector<std::int64_t>,
                                std::vector<double>, std::vector<std::string>>;

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::Double;
  ParamValue default_value;          // std::monostate is not allowed: every parameter has a default
  std::string unit;                  // "" when dimensionless
  std::optional<double> min;         // inclusive, numeric types (and each item of a number list) only
  std::optional<double> max;         // inclusive
  std::string description;           // one line of physical meaning
  bool required = false;             // true: no default, must be given
  std::vector<std::string> choices;  // String, StringList (each item): allowed values (empty = any)
};

// Builders that read like a declaration table.
ParamSpec param_double(std::string name, double def, std::string unit, std::optional<double> min,
                       std::optional<double> max, std::string description);
ParamSpec param_int(std::string name, std::int64_t def, std::string unit, std::optional<double> min,
                    std::optional<double> max, std::string description);
ParamSpec param_bool(std::string name, bool def, std::string description);
ParamSpec param_string(std::string name, std::string def, std::string description,
                       std::vector<std::string> choices = {});
/// Lists: `min`, `max` and `choices` apply to each item.
ParamSpec param_int_list(std::string name, std::vector<std::int64_t> def, std::string unit,
                         std::optional<double> min, std::optional<double> max, std::string description);
ParamSpec param_double_list(std::string name, std::vector<double> def, std::string unit,
                            std::optional<double> min, std::optional<double> max, std::string description);
ParamSpec param_string_list(std::string name, std::vector<std::string> def, std::string description,
                            std::vector<std::string> choices = {});
/// A parameter with no default that must be given (e.g. a model file).
ParamSpec param_required(std::string name, ParamType type, std::string description);

/// A value as written by a user, with where it was written.
struct RawParam {
  std::string text;
  SourceLocation where;
};

using RawParams = std::map<std::string, RawParam>;

/// Typed, validated parameter values. Read with get<T>(name); an undeclared name is a programming error.
class ParamSet {
 public:
  ParamSet() = default;

  bool get_bool(const std::string& name) const;
  std::int64_t get_int(const std::string& name) const;
  double get_double(const std::string& name) const;
  const std::string& get_string(const std::string& name) const;
  const std::vector<std::int64_t>& get_int_list(const std::string& name) const;
  const std::vector<double>& get_double_list(const std::string& name) const;
  const std::vector<std::string>& get_string_list(const std::string& name) const;
  /// The value of any type.
  const ParamValue& value(const std::string& name) const { return at(name); }
  bool has(const std::string& name) const { return values_.count(name) != 0; }
  /// True when the value came from the user rather than the default.
  bool given(const std::string& name) const { return given_.count(name) != 0; }
  /// Where the value was written (empty for defaults).
  SourceLocation where(const std::string& name) const;

  void set(const std::string& name, ParamValue v, SourceLocation where = {});
  const std::map<std::string, ParamValue>& values() const { return values_; }

 private:
  const ParamValue& at(const std::string& name) const;
  std::map<std::string, ParamValue> values_;
  std::map<std::string, SourceLocation> given_;
};

using ParamTable = std::vector<ParamSpec>;

/// Checks raw values against the table: unknown names, unparsable values, out-of-range numbers and
/// missing required parameters throw Error with the value's file and line. `context` names what the
/// parameters belong to ("component `bridge` (bridge_sim)").
ParamSet resolve_params(const ParamTable& table, const RawParams& raw, const std::string& context);

/// Parses "k=v" (command line); the location names the source.
std::pair<std::string, RawParam> parse_key_value(const std::string& kv, const std::string& source);

/// A value formatted as a user would type it: a list as its items joined by ", " (`20, 10`; the empty
/// list as ""). Parsing the text gives the value back, for numbers of up to 10 significant digits and
/// for string items without commas or surrounding whitespace (a one-item list of "" reads back empty).
std::string format_value(const ParamValue& v);

/// A human table of the parameters (for --help and READMEs).
std::string describe_params(const ParamTable& table);

}  // namespace snnpilot
