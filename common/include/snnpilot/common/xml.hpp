// TinyXML2 helpers: one parser for every XML file of the project, errors with file and line.
#pragma once

#include <tinyxml2.h>

#include <memory>
#include <string>

#include "snnpilot/common/error.hpp"
#include "snnpilot/common/params.hpp"

namespace snnpilot::xml {

/// A parsed XML file that remembers its path (for error messages).
struct Document {
  std::string path;
  std::unique_ptr<tinyxml2::XMLDocument> doc;

  const tinyxml2::XMLElement* root() const { return doc->RootElement(); }
  SourceLocation at(const tinyxml2::XMLElement* e) const { return {path, e ? e->GetLineNum() : 0}; }
};

/// Loads and parses `path`; a missing file or malformed XML throws Error naming file and line.
/// `expected_root` (when not empty) must be the root element's name.
Document load(const std::string& path, const std::string& expected_root = "");

/// Required attribute; throws "file:line: <elem> needs attribute `name`".
std::string required_attr(const Document& d, const tinyxml2::XMLElement* e, const char* name);
/// Optional attribute with a fallback.
std::string attr_or(const tinyxml2::XMLElement* e, const char* name, const std::string& fallback);

/// Reads every `<param name="..." value="..."/>` child of `e` (value may also be the element text).
/// Duplicate names are an error.
RawParams read_params(const Document& d, const tinyxml2::XMLElement* e, const char* tag = "param");

}  // namespace snnpilot::xml
