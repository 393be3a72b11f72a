#include "snnpilot/common/xml.hpp"

#include "snnpilot/common/file.hpp"

namespace snnpilot::xml {

Document load(const std::string& path, const std::string& expected_root) {
  Document d{path, std::make_unique<tinyxml2::XMLDocument>()};
  files::check_input_file(path, files::kMaxXmlBytes, "an XML file");
  const tinyxml2::XMLError rc = d.doc->LoadFile(path.c_str());
  if (rc != tinyxml2::XML_SUCCESS) {
    // ErrorStr() is "Error=NAME ErrorID=N (0x..) Line number=L: detail"; keep the name and the detail.
    std::string detail = d.doc->ErrorStr() ? d.doc->ErrorStr() : "";
    const auto colon = detail.find(": ");
    detail = colon == std::string::npos ? std::string() : ": " + detail.substr(colon + 2);
    throw Error({path, d.doc->ErrorLineNum()},
                std::string("malformed XML: ") + tinyxml2::XMLDocument::ErrorIDToName(rc) + detail);
  }
  if (!d.root()) throw Error({path, 1}, "empty XML document");
  if (!expected_root.empty() && expected_root != d.root()->Name())
    throw Error(d.at(d.root()),
                "root element is <" + std::string(d.root()->Name()) + ">, expected <" + expected_root + ">");
  return d;
}

std::string required_attr(const Document& d, const tinyxml2::XMLElement* e, const char* name) {
  const char* v = e->Attribute(name);
  if (!v) throw Error(d.at(e), "<" + std::string(e->Name()) + "> needs attribute `" + name + "`");
  return v;
}

std::string attr_or(const tinyxml2::XMLElement* e, const char* name, const std::string& fallback) {
  const char* v = e->Attribute(name);
  return v ? std::string(v) : fallback;
}

RawParams read_params(const Document& d, const tinyxml2::XMLElement* e, const char* tag) {
  RawParams out;
  for (auto* p = e->FirstChildElement(tag); p; p = p->NextSiblingElement(tag)) {
    const std::string name = required_attr(d, p, "name");
    const char* value = p->Attribute("value");
    if (!value) value = p->GetText();
    if (!value) throw Error(d.at(p), "<" + std::string(tag) + " name=\"" + name + "\"> has no value");
    if (out.count(name))
      throw Error(d.at(p), "parameter `" + name + "` given twice (first at line " +
                               std::to_string(out[name].where.line) + ")");
    out[name] = RawParam{value, d.at(p)};
  }
  return out;
}

}  // namespace snnpilot::xml
