// Writing TOML text by hand (provenance `options`, resolved scenarios): one quoting rule for
// every writer, so what vibiso writes always parses back.
#pragma once

#include <string>
#include <string_view>

namespace vibiso {

// A TOML basic string: "..." with \" \\ \n \t \r escaped and other control characters as
// \uXXXX. Bytes >= 0x80 pass through (UTF-8 text stays readable).
std::string TomlQuote(std::string_view s);

}  // namespace vibiso
