// paramgen: a parameter schema (XML) → the struct it configures and the ParamBinding that fills it, so
// that each parameter's name, member, type, default, unit, range and meaning are written once.
//
//   paramgen SCHEMA.xml OUT.hpp OUT.cpp INCLUDE_PATH_OF_OUT.hpp SCHEMA_AS_SHOWN
//
// Schema (every element and attribute is checked; errors name the file and line):
//   <params struct="SimParams" namespace="snnpilot::sim" binding="sim_param_binding" doc="...">
//     <include header="snnpilot/expert/pid.hpp"/>               headers the member types need
//     <member name="vel_z" type="expert::PidGains" doc="..."/>    a struct-typed member (fields: a.b)
//     <group doc="airframe">                                      a comment over the members below
//       <double name="airframe.mass_kg" member="mass_kg" default="0.035" unit="kg" min="0.01"
//               max="0.2" doc="take-off mass"/>
//       <int name="seed" member="seed" type="std::uint64_t" default="1" min="0" max="9e15" doc="..."/>
//       (type: the member's C++ type when not int / double, e.g. float)
//       <bool name="env.ground_enabled" member="ground_enabled" default="true" doc="..."/>
//       <double name="motor.thrust_scale_m1" member="motor_thrust_scale[0]" .../>   an array element
//       <string name="device" member="device" required="true" doc="..."/>   no default: must be given
//       <int name="baud" member="baud" default_constant="SNN_DECK_BAUD" min="9600" .../>  a constant of an
//       include
//                                                   (its range is a static_assert of the generated source)
//     </group>
//     <enumtype name="Role" values="deck|crazyflie" doc="..."/>   enum class Role and its kRoleNames table
//     <enum name="role" member="role" type="Role" names="kRoleNames" default="deck" doc="..."/>
//                                                   (names: any EnumName table the includes declare)
//   </params>
#include <tinyxml2.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

struct SchemaError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Param {
  std::string kind;  // double | int | bool | string | enum
  std::string name, member, ctype, def, unit, min, max, doc, choices, names;
  bool required = false;
  bool def_is_constant = false;  // def names a constant of the includes
  std::string group_doc;         // the comment of the <group> this parameter opens
  int line = 0;
};

// A member of the struct, in first-use order: plain, array (elements by index) or struct-typed.
struct Field {
  std::string name, type, group_doc, doc;
  std::vector<const Param*> params;  // the parameters that fill it
  bool is_array = false, is_struct = false;
};

// An enum the schema declares: `enum class name { values... }` and its EnumName table k<name>Names.
struct EnumType {
  std::string name, doc;
  std::vector<std::string> values;
};

struct Schema {
  std::string path, struct_name, ns, binding, doc;
  std::string shown;  // the path the generated files name (the schema's place in the source tree)
  std::vector<std::string> includes;
  std::vector<EnumType> enums;
  std::map<std::string, std::pair<std::string, std::string>> struct_members;  // name → (type, doc)
  std::vector<Param> params;
};

std::string at(const std::string& path, const tinyxml2::XMLElement* e) {
  return path + ":" + std::to_string(e->GetLineNum());
}

std::string attr(const std::string& path, const tinyxml2::XMLElement* e, const char* name, bool required,
                 const std::set<std::string>& allowed) {
  for (const auto* a = e->FirstAttribute(); a; a = a->Next())
    if (!allowed.count(a->Name()))
      throw SchemaError(at(path, e) + ": <" + e->Name() + "> has no attribute `" + a->Name() + "`");
  const char* v = e->Attribute(name);
  if (!v && required) throw SchemaError(at(path, e) + ": <" + e->Name() + "> needs `" + name + "`");
  return v ? v : "";
}

std::vector<std::string> split_on(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, sep)) out.push_back(item);
  return out;
}

// A C++ name (`SNN_DECK_BAUD`, `proto::kBaud`) standing for a constant the includes declare.
bool is_identifier(const std::string& t) {
  if (t.empty() || !(std::isalpha(static_cast<unsigned char>(t[0])) || t[0] == '_')) return false;
  for (const char c : t)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':')) return false;
  return true;
}

void check_number(const std::string& where, const std::string& field, const std::string& text, bool integer) {
  if (text.empty()) return;
  char* end = nullptr;
  std::strtod(text.c_str(), &end);
  const bool ok = end && *end == '\0' &&
                  (!integer || text.find_first_of(".") == std::string::npos ||
                   text.find_first_of("eE") != std::string::npos);
  if (!ok) throw SchemaError(where + ": `" + field + "` is `" + text + "`, not a number");
}

Param read_param(const std::string& path, const tinyxml2::XMLElement* e) {
  Param p;
  p.kind = e->Name();
  p.line = e->GetLineNum();
  const std::set<std::string> common = {"name", "member", "default", "doc"};
  std::set<std::string> allowed = common;
  if (p.kind == "double" || p.kind == "int") allowed.insert({"unit", "min", "max", "default_constant"});
  if (p.kind == "int" || p.kind == "double") allowed.insert("type");
  if (p.kind == "string") allowed.insert("choices");
  if (p.kind == "enum") allowed.insert({"type", "names"});
  if (p.kind != "bool" && p.kind != "enum") allowed.insert("required");
  if (p.kind != "double" && p.kind != "int" && p.kind != "bool" && p.kind != "string" && p.kind != "enum")
    throw SchemaError(at(path, e) + ": unknown element <" + p.kind + "> (double, int, bool, string, enum)");
  p.name = attr(path, e, "name", true, allowed);
  p.member = attr(path, e, "member", true, allowed);
  const std::string required = attr(path, e, "required", false, allowed);
  if (!required.empty() && required != "true" && required != "false")
    throw SchemaError(at(path, e) + ": `" + p.name + "`: required is `" + required + "`, not true or false");
  p.required = required == "true";
  const std::string constant =
      p.kind == "double" || p.kind == "int" ? attr(path, e, "default_constant", false, allowed) : "";
  p.def = attr(path, e, "default", !p.required && constant.empty(), allowed);
  if ((p.required || !constant.empty()) && !p.def.empty())
    throw SchemaError(at(path, e) + ": `" + p.name + "` has " +
                      (p.required ? "required=\"true\"" : "default_constant") + " and a default");
  if (p.required)
    for (const char* a : {"unit", "min", "max", "choices", "type"})
      if (e->Attribute(a))
        throw SchemaError(at(path, e) + ": `" + p.name + "` is required: `" + a +
                          "` would not be checked (give the value's checks to the code that reads it)");
  if (!constant.empty()) {
    if (p.required)
      throw SchemaError(at(path, e) + ": `" + p.name + "` is required and has a default_constant");
    if (!is_identifier(constant))
      throw SchemaError(at(path, e) + ": `" + p.name + "`: default_constant `" + constant +
                        "` is not a C++ name");
    p.def = constant;
    p.def_is_constant = true;
  }
  p.doc = attr(path, e, "doc", true, allowed);
  p.unit = attr(path, e, "unit", false, allowed);
  p.min = attr(path, e, "min", false, allowed);
  p.max = attr(path, e, "max", false, allowed);
  p.ctype = p.kind == "int" || p.kind == "double" || p.kind == "enum"
                ? attr(path, e, "type", p.kind == "enum", allowed)
                : "";
  p.names = p.kind == "enum" ? attr(path, e, "names", true, allowed) : "";
  if (p.ctype.empty())
    p.ctype = p.kind == "double" ? "double"
              : p.kind == "int"  ? "int"
              : p.kind == "bool" ? "bool"
                                 : "std::string";
  p.choices = attr(path, e, "choices", false, allowed);
  const std::string where = at(path, e) + ": `" + p.name + "`";
  if ((p.kind == "double" || p.kind == "int") && !p.required && !p.def_is_constant) {
    check_number(where, "default", p.def, p.kind == "int");
    check_number(where, "min", p.min, p.kind == "int");
    check_number(where, "max", p.max, p.kind == "int");
    const double d = std::strtod(p.def.c_str(), nullptr);
    if ((!p.min.empty() && d < std::strtod(p.min.c_str(), nullptr)) ||
        (!p.max.empty() && d > std::strtod(p.max.c_str(), nullptr)))
      throw SchemaError(where + ": default " + p.def + " lies outside [" + p.min + ", " + p.max + "]");
  } else if (p.kind == "double" || p.kind == "int") {
    check_number(where, "min", p.min, p.kind == "int");
    check_number(where, "max", p.max, p.kind == "int");
  }
  if (p.kind == "bool" && p.def != "true" && p.def != "false")
    throw SchemaError(where + ": default `" + p.def + "` is not true or false");
  return p;
}

Schema read_schema(const std::string& path) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS)
    throw SchemaError(path + ":" + std::to_string(doc.ErrorLineNum()) + ": " + doc.ErrorStr());
  const auto* root = doc.RootElement();
  if (!root || std::string(root->Name()) != "params") throw SchemaError(path + ": the root must be <params>");
  Schema s;
  s.path = path;
  const std::set<std::string> root_attrs = {"struct", "namespace", "binding", "doc"};
  s.struct_name = attr(path, root, "struct", true, root_attrs);
  s.ns = attr(path, root, "namespace", true, root_attrs);
  s.binding = attr(path, root, "binding", true, root_attrs);
  s.doc = attr(path, root, "doc", true, root_attrs);
  std::set<std::string> names;
  auto add = [&](const tinyxml2::XMLElement* e, const std::string& group_doc) {
    Param p = read_param(path, e);
    if (!names.insert(p.name).second) throw SchemaError(at(path, e) + ": `" + p.name + "` is declared twice");
    p.group_doc = group_doc;
    s.params.push_back(p);
  };
  for (const auto* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string tag = e->Name();
    if (tag == "include") {
      s.includes.push_back(attr(path, e, "header", true, {"header"}));
    } else if (tag == "member") {
      const std::set<std::string> a = {"name", "type", "doc"};
      s.struct_members[attr(path, e, "name", true, a)] = {attr(path, e, "type", true, a),
                                                          attr(path, e, "doc", false, a)};
    } else if (tag == "enumtype") {
      const std::set<std::string> a = {"name", "values", "doc"};
      EnumType t{attr(path, e, "name", true, a), attr(path, e, "doc", true, a), {}};
      const std::string values = attr(path, e, "values", true, a);
      static const std::set<std::string> keywords = {"auto", "default", "delete", "new",   "class", "enum",
                                                     "int",  "bool",    "true",   "false", "this",  "return"};
      for (const auto& v : split_on(values + "|", '|')) {
        if (!is_identifier(v) || v.find(':') != std::string::npos || keywords.count(v))
          throw SchemaError(at(path, e) + ": enum value `" + v + "` of `" + values + "` is not a C++ name");
        if (std::find(t.values.begin(), t.values.end(), v) != t.values.end())
          throw SchemaError(at(path, e) + ": enum value `" + v + "` is given twice");
        t.values.push_back(v);
      }
      s.enums.push_back(t);
    } else if (tag == "group") {
      const std::string doc = attr(path, e, "doc", true, {"doc"});
      for (const auto* c = e->FirstChildElement(); c; c = c->NextSiblingElement())
        add(c, c == e->FirstChildElement() ? doc : "");
    } else {
      add(e, "");
    }
  }
  return s;
}

std::string cpp_string(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string number(const std::string& text) {
  return text.empty() ? "std::nullopt" : text;
}

// The fields of the struct in first-use order; `base` of a member path: `a` of `a.b`, `m` of `m[2]`.
std::vector<Field> fields(const Schema& s) {
  std::vector<Field> out;
  std::map<std::string, std::size_t> index;
  for (const auto& p : s.params) {
    std::string base = p.member;
    bool is_array = false, is_struct = false;
    if (const auto b = p.member.find('['); b != std::string::npos) {
      base = p.member.substr(0, b), is_array = true;
    } else if (const auto d = p.member.find('.'); d != std::string::npos) {
      base = p.member.substr(0, d), is_struct = true;
      if (!s.struct_members.count(base))
        throw SchemaError(s.path + ":" + std::to_string(p.line) + ": `" + p.member +
                          "` needs a <member name=\"" + base + "\" type=\"...\"/>");
    }
    auto it = index.find(base);
    if (it == index.end()) {
      Field f;
      f.name = base;
      f.is_array = is_array, f.is_struct = is_struct;
      f.type = is_struct ? s.struct_members.at(base).first : p.ctype;
      if (is_struct) f.doc = s.struct_members.at(base).second;
      f.group_doc = p.group_doc;
      it = index.emplace(base, out.size()).first;
      out.push_back(f);
    }
    Field& f = out[it->second];
    if (f.is_array != is_array || f.is_struct != is_struct)
      throw SchemaError(s.path + ":" + std::to_string(p.line) + ": `" + base +
                        "` is used as two kinds of member");
    if (is_array) {
      const std::size_t k = std::stoul(p.member.substr(p.member.find('[') + 1));
      if (k != f.params.size())
        throw SchemaError(s.path + ":" + std::to_string(p.line) + ": `" + p.member +
                          "`: elements go in order from [0]");
    }
    f.params.push_back(&p);
  }
  return out;
}

std::string header(const Schema& s, const std::vector<Field>& fs, const std::string& banner) {
  std::ostringstream o;
  o << banner << "#pragma once\n\n#include <array>\n#include <cstdint>\n#include <string>\n\n"
    << "#include \"snnpilot/common/param_binding.hpp\"\n";
  for (const auto& i : s.includes) o << "#include \"" << i << "\"\n";
  o << "\nnamespace " << s.ns << " {\n\n";
  for (const auto& t : s.enums) {
    o << "/// " << t.doc << "\nenum class " << t.name << " {";
    for (std::size_t k = 0; k < t.values.size(); ++k) o << (k ? ", " : " ") << t.values[k];
    o << " };\ninline constexpr EnumName<" << t.name << "> k" << t.name << "Names[] = {";
    for (std::size_t k = 0; k < t.values.size(); ++k)
      o << (k ? ", " : "") << "{" << t.name << "::" << t.values[k] << ", " << cpp_string(t.values[k]) << "}";
    o << "};\n\n";
  }
  o << "/// " << s.doc << "\n/// Every member's default, unit and range: the"
    << " table of " << s.binding << "().\nstruct " << s.struct_name << " {\n";
  for (const auto& f : fs) {
    if (!f.group_doc.empty()) o << "  // " << f.group_doc << "\n";
    const Param& p = *f.params.front();
    if (f.is_array) {
      o << "  std::array<" << f.type << ", " << f.params.size() << "> " << f.name << " = {";
      for (std::size_t k = 0; k < f.params.size(); ++k) o << (k ? ", " : "") << f.params[k]->def;
      o << "};  ///< " << p.unit << (p.unit.empty() ? "" : " ") << "[" << p.min << ", " << p.max << "] each:";
      for (std::size_t k = 0; k < f.params.size(); ++k) o << (k ? ", " : " ") << f.params[k]->name;
      o << "\n";
    } else if (f.is_struct) {
      o << "  " << f.type << " " << f.name << " = {";
      for (std::size_t k = 0; k < f.params.size(); ++k)
        o << (k ? ", " : "") << "." << f.params[k]->member.substr(f.name.size() + 1) << " = "
          << f.params[k]->def;
      o << "};";
      if (!f.doc.empty()) o << "  ///< " << f.doc;
      o << "\n";
    } else {
      const std::string def = p.kind == "enum"
                                  ? "*snnpilot::value_of(" + p.names + ", " + cpp_string(p.def) + ")"
                              : p.required ? (p.kind == "string" ? std::string("{}") : std::string("0"))
                              : p.kind == "string" ? cpp_string(p.def)
                                                   : p.def;
      o << "  " << f.type << " " << f.name << " = " << def << ";  ///< ";
      if (p.required) o << "required: ";
      if (p.kind == "double" || p.kind == "int")
        o << p.unit << (p.unit.empty() ? "" : " ") << "[" << p.min << ", " << p.max << "]: ";
      o << p.doc << "\n";
    }
  }
  o << "\n  bool operator==(const " << s.struct_name
    << "&) const = default;\n};\n\n/// The declarations (params.hpp: name, default, unit, range, meaning), "
       "each bound to its member.\n"
    << "const ParamBinding<" << s.struct_name << ">& " << s.binding << "();\n\n}  // namespace " << s.ns
    << "\n";
  return o.str();
}

// What the compiler checks of the schema: a constant default lies in its range, an enum default is a name
// of its table.
std::string compile_checks(const Schema& s) {
  std::string out;
  for (const auto& p : s.params) {
    if (p.def_is_constant) {
      std::string cond;
      if (!p.min.empty()) cond += p.def + " >= " + p.min;
      if (!p.max.empty()) cond += (cond.empty() ? "" : " && ") + p.def + " <= " + p.max;
      if (!cond.empty())
        out += "static_assert(" + cond + ", " +
               cpp_string(s.shown + ":" + std::to_string(p.line) + ": `" + p.name + "`: default " + p.def +
                          " outside [" + p.min + ", " + p.max + "]") +
               ");\n";
    }
    if (p.kind == "enum")
      out += "static_assert(snnpilot::value_of(" + p.names + ", " + cpp_string(p.def) + ").has_value(), " +
             cpp_string(s.shown + ":" + std::to_string(p.line) + ": `" + p.name + "`: default `" + p.def +
                        "` is not a name of " + p.names) +
             ");\n";
  }
  return out.empty() ? out : out + "\n";
}

std::string source(const Schema& s, const std::string& banner, const std::string& include) {
  std::ostringstream o;
  o << banner << "#include \"" << include << "\"\n\nnamespace " << s.ns << " {\n\n"
    << compile_checks(s) << "const ParamBinding<" << s.struct_name << ">& " << s.binding
    << "() {\n  using S = " << s.struct_name
    << ";\n  static const ParamBinding<S> binding = ParamBinding<S>()\n";
  for (const auto& p : s.params) {
    std::string spec;
    if (p.required) {
      const std::string type = p.kind == "double" ? "Double" : p.kind == "int" ? "Int" : "String";
      spec = "param_required(" + cpp_string(p.name) + ", ParamType::" + type + ", " + cpp_string(p.doc) + ")";
    } else if (p.kind == "enum")
      spec = "param_string(" + cpp_string(p.name) + ", " + cpp_string(p.def) + ", " + cpp_string(p.doc) + ")";
    else if (p.kind == "double")
      spec = "param_double(" + cpp_string(p.name) + ", " + p.def + ", " + cpp_string(p.unit) + ", " +
             number(p.min) + ", " + number(p.max) + ", " + cpp_string(p.doc) + ")";
    else if (p.kind == "int")
      spec = "param_int(" + cpp_string(p.name) + ", " + p.def + ", " + cpp_string(p.unit) + ", " +
             number(p.min) + ", " + number(p.max) + ", " + cpp_string(p.doc) + ")";
    else if (p.kind == "bool")
      spec = "param_bool(" + cpp_string(p.name) + ", " + p.def + ", " + cpp_string(p.doc) + ")";
    else {
      std::string choices;
      for (const auto& c : split_on(p.choices, '|')) choices += (choices.empty() ? "" : ", ") + cpp_string(c);
      spec = "param_string(" + cpp_string(p.name) + ", " + cpp_string(p.def) + ", " + cpp_string(p.doc) +
             ", {" + choices + "})";
    }
    const auto dot = p.member.find('.');
    if (p.kind == "enum") {
      if (dot != std::string::npos || p.member.find('[') != std::string::npos)
        throw SchemaError(s.path + ":" + std::to_string(p.line) + ": `" + p.member +
                          "`: an enum goes into a plain member");
      o << "      .bind_enum(&S::" << p.member << ", " << spec << ", " << p.names << ")\n";
    } else if (p.member.find('[') != std::string::npos) {
      const std::string get = p.kind == "double" ? "double"
                              : p.kind == "int"  ? "std::int64_t"
                              : p.kind == "bool" ? "bool"
                                                 : "std::string";
      o << "      .bind_with(" << spec << ",\n                 [](S& s, const ParamValue& v) { s." << p.member
        << " = static_cast<" << p.ctype << ">(std::get<" << get << ">(v)); })\n";
    } else if (dot != std::string::npos) {
      const std::string base = p.member.substr(0, dot);
      o << "      .bind(&S::" << base << ", &" << s.struct_members.at(base).first
        << "::" << p.member.substr(dot + 1) << ", " << spec << ")\n";
    } else {
      o << "      .bind(&S::" << p.member << ", " << spec << ")\n";
    }
  }
  o << "      ;\n  return binding;\n}\n\n}  // namespace " << s.ns << "\n";
  return o.str();
}

void write_if_changed(const std::string& path, const std::string& text) {
  {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream old;
    if (in && (old << in.rdbuf(), old.str() == text)) return;
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out.flush()) throw SchemaError(path + ": cannot write");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 6) {
    std::cerr << "usage: paramgen SCHEMA.xml OUT.hpp OUT.cpp INCLUDE_PATH_OF_OUT.hpp SCHEMA_AS_SHOWN\n";
    return 2;
  }
  try {
    Schema s = read_schema(argv[1]);
    s.shown = argv[5];
    const std::vector<Field> fs = fields(s);
    const std::string banner = "// Generated by common/gen/paramgen from " + std::string(argv[5]) +
                               ". Do not edit: change the schema.\n";
    const std::string hpp = header(s, fs, banner), cpp = source(s, banner, argv[4]);
    write_if_changed(argv[2], hpp);
    write_if_changed(argv[3], cpp);
  } catch (const SchemaError& e) {
    std::cerr << "paramgen: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "paramgen: " << argv[1] << ": " << e.what() << "\n";
    return 1;
  }
  return 0;
}
