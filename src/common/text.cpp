#include "cotrans/common/text.hpp"

namespace cotrans {

namespace {

// length of the valid UTF-8 sequence at s[i] (0: invalid); sets cp to its code point
std::size_t utf8Sequence(std::string_view s, std::size_t i, char32_t& cp) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[i + k]); };
  const unsigned char c = b(0);
  std::size_t n;
  char32_t min;
  if (c < 0x80) {
    cp = c;
    return 1;
  }
  if ((c & 0xe0) == 0xc0) {
    n = 2, cp = c & 0x1f, min = 0x80;
  } else if ((c & 0xf0) == 0xe0) {
    n = 3, cp = c & 0x0f, min = 0x800;
  } else if ((c & 0xf8) == 0xf0) {
    n = 4, cp = c & 0x07, min = 0x10000;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((b(k) & 0xc0) != 0x80) return 0;
    cp = (cp << 6) | (b(k) & 0x3f);
  }
  // overlong forms, UTF-16 surrogates and code points beyond U+10FFFF are not UTF-8
  if (cp < min || (cp >= 0xd800 && cp <= 0xdfff) || cp > 0x10ffff) return 0;
  return n;
}

}  // namespace

std::string printable(std::string_view s) {
  std::string out;
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c >= 0x20 && c < 0x7f) {
      out += ch;
    } else {
      static const char* const hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

std::string nameProblem(std::string_view name) {
  if (name.empty()) return "non-empty string expected";
  if (name.size() > kMaxNameBytes)
    return "at most " + std::to_string(kMaxNameBytes) + " bytes expected, got " +
           std::to_string(name.size());
  for (std::size_t i = 0; i < name.size();) {
    char32_t cp = 0;
    const std::size_t n = utf8Sequence(name, i, cp);
    if (n == 0)
      return "valid UTF-8 expected (invalid byte at offset " + std::to_string(i) + " in '" +
             printable(name) + "')";
    if (cp < 0x20 || cp == 0x7f || (cp >= 0x80 && cp <= 0x9f))
      return "no control characters expected (one at offset " + std::to_string(i) + " in '" +
             printable(name) + "')";
    if (cp == '/' || cp == '\\')
      return "no path separator ('/' or '\\') expected: the name becomes a directory name, got '" +
             printable(name) + "'";
    i += n;
  }
  if (name.front() == '.')
    return "must not start with '.' (the name becomes a directory name), got '" + printable(name) +
           "'";
  if (name.find("..") != std::string_view::npos)
    return "must not contain '..' (the name becomes a directory name), got '" + printable(name) +
           "'";
  return {};
}

}  // namespace cotrans
