#pragma once
// Base64 (RFC 4648 §4, the standard alphabet with '=' padding, no line
// breaks), for images inlined into report.html as data: URIs.
#include <cstdint>
#include <string>
#include <vector>

namespace forestinv::report {

std::string Base64Encode(const std::vector<uint8_t>& bytes);
// "data:<mime>;base64,<Base64Encode(bytes)>".
std::string DataUri(const std::string& mime_type, const std::vector<uint8_t>& bytes);

}  // namespace forestinv::report
