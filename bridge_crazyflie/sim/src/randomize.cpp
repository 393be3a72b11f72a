#include "snnpilot/sim/randomize.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <fmt/printf.h>

#include "snnpilot/common/xml.hpp"
#include "snnpilot/sim/params.hpp"
#include "snnpilot/types/rng.hpp"

namespace snnpilot::sim {
namespace {

// The randomisation's stream of a flight's seed, apart from the simulator's (State::rng) and the constant
// torque's.
constexpr std::uint64_t kRandomizeStream = 0x72616e646f6d697aull;  // "randomiz"

std::string declared_range(const ParamSpec& s) {
  std::ostringstream os;
  os << "[" << *s.min << ", " << *s.max << "]";
  if (!s.unit.empty()) os << " " << s.unit;
  return os.str();
}

// A bound, checked as a value of the parameter (number, integer for int parameters, declared range).
double parse_bound(const ParamSpec& spec, const std::string& text, const SourceLocation& where,
                   const char* field) {
  const ParamSet one = resolve_params({spec}, {{spec.name, RawParam{text, where}}},
                                      std::string("<randomize> field `") + field + "`");
  return one.get_double(spec.name);
}

}  // namespace

Randomization load_randomization(const std::string& path) {
  const auto doc = xml::load(path, "randomize");
  const ParamTable& table = sim_param_table();
  Randomization r;
  r.path = path;
  for (auto* e = doc.root()->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const SourceLocation where = doc.at(e);
    if (std::string(e->Name()) != "param")
      throw Error(where, "<randomize>: unexpected element <" + std::string(e->Name()) +
                             ">; use <param name=\"..\" lo=\"..\" hi=\"..\" [dist=\"uniform|loguniform\"]/>");
    for (auto* a = e->FirstAttribute(); a; a = a->Next()) {
      const std::string n = a->Name();
      if (n != "name" && n != "lo" && n != "hi" && n != "dist")
        throw Error(where, "<randomize>: unknown attribute `" + n + "`; allowed: name, lo, hi, dist");
    }
    RandomRange rr;
    rr.where = where;
    rr.name = xml::required_attr(doc, e, "name");
    const auto spec =
        std::find_if(table.begin(), table.end(), [&](const ParamSpec& s) { return s.name == rr.name; });
    if (spec == table.end())
      throw Error(where, "<randomize> field `name`: `" + rr.name +
                             "` is not a simulator parameter (`snnpilot sim-config` lists them)");
    if (rr.name == "seed" || (spec->type != ParamType::Double && spec->type != ParamType::Int) ||
        !spec->min || !spec->max)
      throw Error(where, "<randomize> field `name`: `" + rr.name +
                             "` cannot be randomised (only bounded numeric parameters other than seed)");
    for (const auto& prev : r.ranges)
      if (prev.name == rr.name)
        throw Error(where, "<randomize>: `" + rr.name + "` given twice (first at line " +
                               std::to_string(prev.where.line) + ")");
    rr.integer = spec->type == ParamType::Int;
    rr.lo = parse_bound(*spec, xml::required_attr(doc, e, "lo"), where, "lo");
    rr.hi = parse_bound(*spec, xml::required_attr(doc, e, "hi"), where, "hi");
    if (rr.lo > rr.hi) {
      std::ostringstream os;
      os << "<randomize> `" << rr.name << "`: lo = " << rr.lo << " is above hi = " << rr.hi
         << "; need lo <= hi inside " << declared_range(*spec);
      throw Error(where, os.str());
    }
    const std::string dist = xml::attr_or(e, "dist", "uniform");
    if (dist == "loguniform") {
      rr.log_uniform = true;
      if (rr.lo <= 0)
        throw Error(where, "<randomize> field `lo` of `" + rr.name +
                               "`: dist=\"loguniform\" needs lo > 0 (allowed " + declared_range(*spec) + ")");
    } else if (dist != "uniform") {
      throw Error(where, "<randomize> field `dist` of `" + rr.name + "` = \"" + dist +
                             "\": expected uniform or loguniform");
    }
    r.ranges.push_back(rr);
  }
  return r;
}

RawParams draw_randomization(const Randomization& r, std::uint64_t seed) {
  Rng rng = Rng::from_seed(seed ^ kRandomizeStream);
  RawParams out;
  for (const auto& rr : r.ranges) {
    const double u = rng.uniform();  // one draw per range, in the file's order
    std::string text;
    if (rr.integer) {
      const auto lo = static_cast<std::int64_t>(rr.lo), hi = static_cast<std::int64_t>(rr.hi);
      const auto v = std::min(hi, lo + static_cast<std::int64_t>(std::floor(u * double(hi - lo + 1))));
      text = std::to_string(v);
    } else {
      double v = rr.log_uniform ? std::exp(std::log(rr.lo) + u * (std::log(rr.hi) - std::log(rr.lo)))
                                : rr.lo + u * (rr.hi - rr.lo);
      v = std::clamp(v, rr.lo, rr.hi);
      text = fmt::sprintf("%.17g", v);
    }
    out[rr.name] = RawParam{text, rr.where};
  }
  return out;
}

}  // namespace snnpilot::sim
