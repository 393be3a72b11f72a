#include "snnpilot/common/params.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <functional>
#include <iomanip>
#include <sstream>

#include "snnpilot/common/enum_names.hpp"

namespace snnpilot {

namespace {
constexpr EnumName<ParamType> kParamTypeNames[] = {{ParamType::Bool, "bool"},
                                                   {ParamType::Int, "int"},
                                                   {ParamType::Double, "double"},
                                                   {ParamType::String, "string"},
                                                   {ParamType::IntList, "int list"},
                                                   {ParamType::DoubleList, "double list"},
                                                   {ParamType::StringList, "string list"}};
}  // namespace

const char* to_string(ParamType t) {
  return name_of(kParamTypeNames, t);
}

ParamType element_type(ParamType t) {
  switch (t) {
    case ParamType::IntList:
      return ParamType::Int;
    case ParamType::DoubleList:
      return ParamType::Double;
    case ParamType::StringList:
      return ParamType::String;
    default:
      return t;
  }
}

namespace {
ParamSpec make_spec(std::string name, ParamType type, ParamValue def, std::string unit,
                    std::optional<double> min, std::optional<double> max, std::string description) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = type;
  s.default_value = std::move(def);
  s.unit = std::move(unit);
  s.min = min;
  s.max = max;
  s.description = std::move(description);
  return s;
}
}  // namespace

ParamSpec param_double(std::string name, double def, std::string unit, std::optional<double> min,
                       std::optional<double> max, std::string description) {
  return make_spec(std::move(name), ParamType::Double, def, std::move(unit), min, max,
                   std::move(description));
}
ParamSpec param_int(std::string name, std::int64_t def, std::string unit, std::optional<double> min,
                    std::optional<double> max, std::string description) {
  return make_spec(std::move(name), ParamType::Int, def, std::move(unit), min, max, std::move(description));
}
ParamSpec param_bool(std::string name, bool def, std::string description) {
  return make_spec(std::move(name), ParamType::Bool, def, "", {}, {}, std::move(description));
}
ParamSpec param_string(std::string name, std::string def, std::string description,
                       std::vector<std::string> choices) {
  ParamSpec s =
      make_spec(std::move(name), ParamType::String, std::move(def), "", {}, {}, std::move(description));
  s.choices = std::move(choices);
  return s;
}
ParamSpec param_int_list(std::string name, std::vector<std::int64_t> def, std::string unit,
                         std::optional<double> min, std::optional<double> max, std::string description) {
  return make_spec(std::move(name), ParamType::IntList, std::move(def), std::move(unit), min, max,
                   std::move(description));
}
ParamSpec param_double_list(std::string name, std::vector<double> def, std::string unit,
                            std::optional<double> min, std::optional<double> max, std::string description) {
  return make_spec(std::move(name), ParamType::DoubleList, std::move(def), std::move(unit), min, max,
                   std::move(description));
}
ParamSpec param_string_list(std::string name, std::vector<std::string> def, std::string description,
                            std::vector<std::string> choices) {
  ParamSpec s =
      make_spec(std::move(name), ParamType::StringList, std::move(def), "", {}, {}, std::move(description));
  s.choices = std::move(choices);
  return s;
}
ParamSpec param_required(std::string name, ParamType type, std::string description) {
  ParamValue def;
  switch (type) {
    case ParamType::Bool:
      def = false;
      break;
    case ParamType::Int:
      def = std::int64_t{0};
      break;
    case ParamType::Double:
      def = 0.0;
      break;
    case ParamType::String:
      def = std::string();
      break;
    case ParamType::IntList:
      def = std::vector<std::int64_t>();
      break;
    case ParamType::DoubleList:
      def = std::vector<double>();
      break;
    case ParamType::StringList:
      def = std::vector<std::string>();
      break;
  }
  ParamSpec s = make_spec(std::move(name), type, def, "", {}, {}, std::move(description));
  s.required = true;
  return s;
}

namespace {
// A value as text, a list's items joined by ", ".
struct FormatValue {
  std::string operator()(bool b) const { return b ? "true" : "false"; }
  std::string operator()(std::int64_t i) const { return std::to_string(i); }
  std::string operator()(double d) const {
    std::ostringstream os;
    os << std::setprecision(10) << d;
    return os.str();
  }
  std::string operator()(const std::string& s) const { return s; }
  template <class T>
  std::string operator()(const std::vector<T>& items) const {
    std::string out;
    for (std::size_t k = 0; k < items.size(); ++k) out += (k ? ", " : "") + (*this)(items[k]);
    return out;
  }
};
}  // namespace

std::string format_value(const ParamValue& v) {
  return std::visit(FormatValue{}, v);
}

namespace {

// The allowed range of `s`'s values, or of each item of a list.
std::string range_text(const ParamSpec& s) {
  std::ostringstream os;
  if (s.min && s.max) {
    os << "[" << *s.min << ", " << *s.max << "]";
  } else if (s.min) {
    os << ">= " << *s.min;
  } else if (s.max) {
    os << "<= " << *s.max;
  } else {
    os << "any " << to_string(element_type(s.type));
  }
  if (!s.unit.empty()) os << " " << s.unit;
  return os.str();
}

std::string trim(const std::string& s) {
  auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

// An integer in decimal, with an optional sign ('+' as strtol takes it).
bool parse_int(const std::string& text, std::int64_t& v) {
  const char* b = text.data();
  const char* e = text.data() + text.size();
  if (b != e && *b == '+' && e - b > 1 && b[1] != '-') ++b;
  auto [p, ec] = std::from_chars(b, e, v);
  return ec == std::errc() && p == e && b != e;
}

// `text` (trimmed) as a scalar of `type` (Bool, Int, Double or String), checked against `spec`'s range or
// choices. Returns why it is refused ("" when accepted; `out` then holds it).
std::string parse_scalar(const ParamSpec& spec, ParamType type, const std::string& text, ParamValue& out) {
  switch (type) {
    case ParamType::Bool: {
      if (text == "true" || text == "1" || text == "yes" || text == "on") {
        out = true;
        return "";
      }
      if (text == "false" || text == "0" || text == "no" || text == "off") {
        out = false;
        return "";
      }
      return "expected a bool (true/false)";
    }
    case ParamType::Int: {
      std::int64_t v = 0;
      if (!parse_int(text, v)) return "expected an integer, allowed " + range_text(spec);
      if ((spec.min && static_cast<double>(v) < *spec.min) ||
          (spec.max && static_cast<double>(v) > *spec.max))
        return "out of range, allowed " + range_text(spec);
      out = v;
      return "";
    }
    case ParamType::Double: {
      double v = 0;
      std::size_t used = 0;
      try {
        v = std::stod(text, &used);
      } catch (...) {
        used = 0;
      }
      if (used == 0 || used != text.size()) return "expected a number, allowed " + range_text(spec);
      if (!std::isfinite(v)) return "not a finite number";
      if ((spec.min && v < *spec.min) || (spec.max && v > *spec.max))
        return "out of range, allowed " + range_text(spec);
      out = v;
      return "";
    }
    case ParamType::String: {
      if (!spec.choices.empty() &&
          std::find(spec.choices.begin(), spec.choices.end(), text) == spec.choices.end()) {
        std::string list;
        for (auto& c : spec.choices) list += (list.empty() ? "" : ", ") + c;
        return "expected one of: " + list;
      }
      out = text;
      return "";
    }
    default:
      return "unknown type";
  }
}

// `text` split at commas, each item trimmed; "" is no items.
std::vector<std::string> split_items(const std::string& text) {
  std::vector<std::string> out;
  if (text.empty()) return out;
  std::size_t b = 0;
  for (;;) {
    const std::size_t comma = text.find(',', b);
    out.push_back(trim(text.substr(b, comma == std::string::npos ? std::string::npos : comma - b)));
    if (comma == std::string::npos) return out;
    b = comma + 1;
  }
}

template <class T>
ParamValue parse_list(const ParamSpec& spec, const std::string& text,
                      const std::function<Error(const std::string&)>& fail) {
  const std::vector<std::string> items = split_items(text);
  std::vector<T> out;
  out.reserve(items.size());
  for (std::size_t k = 0; k < items.size(); ++k) {
    ParamValue item;
    const std::string why = parse_scalar(spec, element_type(spec.type), items[k], item);
    if (!why.empty())
      throw fail("item " + std::to_string(k + 1) + " of " + std::to_string(items.size()) + ", `" + items[k] +
                 "`: " + why);
    out.push_back(std::get<T>(std::move(item)));
  }
  return out;
}

ParamValue parse_value(const ParamSpec& spec, const RawParam& raw, const std::string& context) {
  const std::string text = trim(raw.text);
  const std::function<Error(const std::string&)> fail = [&](const std::string& why) {
    return Error(raw.where, context + ": parameter `" + spec.name + "` = \"" + raw.text + "\": " + why);
  };
  switch (spec.type) {
    case ParamType::IntList:
      return parse_list<std::int64_t>(spec, text, fail);
    case ParamType::DoubleList:
      return parse_list<double>(spec, text, fail);
    case ParamType::StringList:
      return parse_list<std::string>(spec, text, fail);
    default: {
      ParamValue v;
      const std::string why = parse_scalar(spec, spec.type, text, v);
      if (!why.empty()) throw fail(why);
      return v;
    }
  }
}

}  // namespace

const ParamValue& ParamSet::at(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) throw Error("internal: parameter `" + name + "` was never declared");
  return it->second;
}
bool ParamSet::get_bool(const std::string& name) const {
  return std::get<bool>(at(name));
}
std::int64_t ParamSet::get_int(const std::string& name) const {
  return std::get<std::int64_t>(at(name));
}
double ParamSet::get_double(const std::string& name) const {
  const auto& v = at(name);
  if (auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  return std::get<double>(v);
}
const std::string& ParamSet::get_string(const std::string& name) const {
  return std::get<std::string>(at(name));
}
const std::vector<std::int64_t>& ParamSet::get_int_list(const std::string& name) const {
  return std::get<std::vector<std::int64_t>>(at(name));
}
const std::vector<double>& ParamSet::get_double_list(const std::string& name) const {
  return std::get<std::vector<double>>(at(name));
}
const std::vector<std::string>& ParamSet::get_string_list(const std::string& name) const {
  return std::get<std::vector<std::string>>(at(name));
}
SourceLocation ParamSet::where(const std::string& name) const {
  auto it = given_.find(name);
  return it == given_.end() ? SourceLocation{} : it->second;
}
void ParamSet::set(const std::string& name, ParamValue v, SourceLocation where) {
  values_[name] = std::move(v);
  if (!where.file.empty()) given_[name] = std::move(where);
}

ParamSet resolve_params(const ParamTable& table, const RawParams& raw, const std::string& context) {
  for (const auto& [key, value] : raw) {
    const std::string& name = key;  // clang before 16 cannot capture a structured binding (fuzz targets)
    auto it = std::find_if(table.begin(), table.end(), [&](const ParamSpec& s) { return s.name == name; });
    if (it == table.end()) {
      std::string known;
      for (auto& s : table) known += (known.empty() ? "" : ", ") + s.name;
      throw Error(value.where, context + ": unknown parameter `" + name +
                                   "` (known: " + (known.empty() ? "none" : known) + ")");
    }
  }
  ParamSet out;
  for (const auto& spec : table) {
    auto it = raw.find(spec.name);
    if (it == raw.end()) {
      if (spec.required)
        throw Error(context + ": missing required parameter `" + spec.name + "` (" + to_string(spec.type) +
                    ": " + spec.description + ")");
      out.set(spec.name, spec.default_value);
      continue;
    }
    SourceLocation where = it->second.where;
    if (where.file.empty()) where.file.push_back('?');  // given, but from nowhere named
    out.set(spec.name, parse_value(spec, it->second, context), where);
  }
  return out;
}

std::pair<std::string, RawParam> parse_key_value(const std::string& kv, const std::string& source) {
  auto eq = kv.find('=');
  if (eq == std::string::npos || eq == 0) throw Error({source, 0}, "expected key=value, got \"" + kv + "\"");
  return {trim(kv.substr(0, eq)), RawParam{kv.substr(eq + 1), {source, 0}}};
}

std::string describe_params(const ParamTable& table) {
  std::ostringstream os;
  int type_width = 7;
  for (const auto& s : table)
    type_width = std::max(type_width, static_cast<int>(std::string(to_string(s.type)).size()));
  for (const auto& s : table) {
    os << "  " << std::left << std::setw(24) << s.name << " " << std::setw(type_width) << to_string(s.type)
       << " ";
    if (s.required) {
      os << std::setw(14) << "(required)";
    } else {
      std::string def = "=";
      def += format_value(s.default_value);
      os << std::setw(14) << def;
    }
    os << " " << range_text(s);
    if (!s.choices.empty()) {
      os << " {";
      for (std::size_t i = 0; i < s.choices.size(); ++i) os << (i ? "|" : "") << s.choices[i];
      os << "}";
    }
    os << "  " << s.description << "\n";
  }
  return os.str();
}

}  // namespace snnpilot
