// A structural check of MAT-file v5 (MATLAB -v6/-v7) variables before matio reads them.
//
// matio trusts the sizes a v5 file declares: a dimensions element claiming 4 GB makes it allocate
// 8 GB (and then loop over a billion dimensions), a struct claiming 2^31 fields allocates a
// pointer per field. A damaged or hostile .mat must give a one-line InputError instead, so
// MatReader (mat_reader.h) walks every variable's element tags first (the MAT-File Format
// reference, "Data Element Format" and "miMATRIX Format") and refuses any that contradicts the
// file:
//   - an element larger than what is left of its parent (the file, or the enclosing miMATRIX);
//   - a variable whose array flags are not an 8-byte miUINT32 element, whose dimensions are not
//     an miINT32 element of 2 to kMat5MaxRank dimensions, or whose dimensions are negative;
//   - a numeric, char or logical variable with more elements than its data element has bytes;
//   - a cell or struct with more elements (x fields) than 8-byte tags fit in its bytes, a struct
//     whose field-name length is 0 or does not divide its names, nesting deeper than
//     kMat5MaxDepth;
//   - a compressed variable (miCOMPRESSED) that is not a zlib stream, or whose inflated variable
//     would be larger than kMat5MaxDeflateRatio x its compressed bytes (deflate cannot do better).
// Compressed variables are checked on their first kMat5InflatePrefix inflated bytes (the headers
// of the variable and, for cells and structs, of the fields found there); numeric data is never
// inflated or read here. Big-endian files ("MI") are read byte-swapped.
#pragma once

#include <cstdint>
#include <string>

namespace vibiso {

inline constexpr int kMat5MaxRank = 32;
inline constexpr int kMat5MaxDepth = 32;
// zlib's deflate compresses at most 1032:1 (zlib's technical details: a run of one byte).
inline constexpr int64_t kMat5MaxDeflateRatio = 1032;
inline constexpr int64_t kMat5InflatePrefix = int64_t{1} << 20;

// Throws InputError "<path>: damaged MAT-file: <what> (variable N at byte B)" on the first
// contradiction. `path` must be a v5 MAT-file (its 128-byte header is skipped unread).
void CheckMat5Structure(const std::string& path);

}  // namespace vibiso
