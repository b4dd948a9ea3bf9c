// Internal to report/: escaping text for a document format as a table of the characters it
// replaces, so HtmlEscape, MarkdownEscape and TexEscape differ only in their tables.
#pragma once

#include <cstddef>
#include <string>

namespace vibiso::report_internal {

struct CharReplacement {
  char c;
  const char* with;
};

// `text` with every character listed in `table` replaced by its entry's text; the others are
// copied unchanged.
template <std::size_t N>
std::string ReplaceChars(const std::string& text, const CharReplacement (&table)[N]) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    const CharReplacement* hit = nullptr;
    for (const CharReplacement& r : table) {
      if (r.c == c) {
        hit = &r;
        break;
      }
    }
    if (hit != nullptr) {
      out += hit->with;
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace vibiso::report_internal
