// Text placed in XML, HTML or SVG markup: `<`, `>`, `&` and `"` as entities, so that a label or a file's
// contents cannot end an element or an attribute.
#pragma once

#include <string>

namespace snnpilot {

std::string markup_escape(const std::string& s);

}  // namespace snnpilot
