// SHA-256 of a file's bytes, for the provenance record of every output (OpenSSL EVP).
#pragma once

#include <string>

namespace vibiso {

// Lowercase hex digest (64 characters), the same as `sha256sum FILE`. Reads in 1 MiB blocks.
// Throws InputError naming the path if it cannot be read.
std::string Sha256File(const std::string& path);

// Digest of a byte string (for tests and in-memory inputs).
std::string Sha256Bytes(const std::string& bytes);

}  // namespace vibiso
