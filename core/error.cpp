#include "il/core/error.h"

#include <algorithm>
#include <cstdio>

namespace il {
namespace {

bool isContinuationByte(unsigned char c) {
  return (c & 0xC0) == 0x80;
}

}  // namespace

std::string printableMessage(std::string_view text, std::size_t maxBytes) {
  std::string out;
  out.reserve(std::min(text.size(), maxBytes + 64));
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c < 0x20 || c == 0x7F) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\x%02x", c);
      out += escaped;
    } else {
      out += ch;
    }
  }
  if (out.size() <= maxBytes) return out;
  // Keep the start (file, JSON path: what the reader needs) and a little of the end.
  std::size_t head = maxBytes * 4 / 5, tail = out.size() - maxBytes / 5;
  while (head > 0 && isContinuationByte(static_cast<unsigned char>(out[head]))) --head;
  while (tail < out.size() && isContinuationByte(static_cast<unsigned char>(out[tail]))) ++tail;
  return out.substr(0, head) + "[... " + std::to_string(tail - head) + " bytes cut ...]" +
         out.substr(tail);
}

}  // namespace il
