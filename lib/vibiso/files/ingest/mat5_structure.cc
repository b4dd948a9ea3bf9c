#include "vibiso/files/ingest/mat5_structure.h"

#include <sys/stat.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "vibiso/core/error.h"

namespace vibiso {
namespace {

// Data types and array classes of the MAT-File Format reference (Tables 1-1 and 1-3).
constexpr uint32_t kMiInt8 = 1;
constexpr uint32_t kMiInt32 = 5;
constexpr uint32_t kMiUint32 = 6;
constexpr uint32_t kMiMatrix = 14;
constexpr uint32_t kMiCompressed = 15;
constexpr uint32_t kMxCell = 1;
constexpr uint32_t kMxStruct = 2;
constexpr uint32_t kMxObject = 3;
constexpr uint32_t kMxChar = 4;
constexpr uint32_t kMxSparse = 5;
constexpr uint32_t kMxDouble = 6;
constexpr uint32_t kMxUint64 = 15;
constexpr int64_t kMat5HeaderBytes = 128;
constexpr int64_t kTagBytes = 8;

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

// One variable's bytes as far as they are at hand: `have` bytes of `declared` (the element's
// declared size); checks needing bytes beyond `have` are skipped, sizes are always checked
// against `declared`.
class Mat5Checker {
 public:
  Mat5Checker(const std::string& path, bool swap, int variable, int64_t offset)
      : path_(path), swap_(swap), variable_(variable), offset_(offset) {}

  // The body of an miMATRIX element: bytes [b, b + have) of `declared` bytes.
  void Matrix(const uint8_t* b, int64_t have, int64_t declared, int depth) {
    if (depth > kMat5MaxDepth) {
      Fail("cells or structs nested more than " + std::to_string(kMat5MaxDepth) + " deep");
    }
    if (declared == 0) return;  // an empty miMATRIX (MATLAB writes them for empty cells)
    int64_t pos = 0;
    Tag flags;
    if (!Next(b, have, declared, &pos, &flags)) return;
    if (flags.type != kMiUint32 || flags.size != 8) {
      Fail("array flags are not an 8-byte miUINT32 element");
    }
    if (flags.data + 8 > have) return;
    const uint32_t cls = U32(b + flags.data) & 0xffu;
    Tag dims;
    if (!Next(b, have, declared, &pos, &dims)) return;
    if (dims.type != kMiInt32 || dims.size % 4 != 0 || dims.size < 8 ||
        dims.size > 4 * kMat5MaxRank) {
      Fail("dimensions are not an miINT32 element of 2 to " + std::to_string(kMat5MaxRank) +
           " dimensions");
    }
    if (dims.data + dims.size > have) return;
    int64_t numel = 1;
    for (int64_t d = 0; d < dims.size / 4; ++d) {
      const auto n = static_cast<int32_t>(U32(b + dims.data + 4 * d));
      if (n < 0) Fail("negative dimension " + std::to_string(n));
      // Saturates at 2^62 (no overflow); any bound below refuses such a count anyway.
      numel = (n != 0 && numel > (int64_t{1} << 62) / n) ? (int64_t{1} << 62) : numel * n;
    }
    Tag name;
    if (!Next(b, have, declared, &pos, &name)) return;
    if (name.type != kMiInt8) Fail("array name is not an miINT8 element");
    const int64_t left = declared - pos;  // bytes after the name
    if ((cls >= kMxDouble && cls <= kMxUint64) || cls == kMxChar) {
      Tag real;
      if (numel > 0 && !Next(b, have, declared, &pos, &real)) return;
      if (numel > 0 && numel > real.size) {
        Fail(std::to_string(numel) + " elements in a data element of " + std::to_string(real.size) +
             " bytes");
      }
    } else if (cls == kMxCell) {
      if (numel > left / kTagBytes) {
        Fail("a cell of " + std::to_string(numel) + " elements in " + std::to_string(left) +
             " bytes");
      }
      Children(b, have, declared, &pos, numel, depth);
    } else if (cls == kMxStruct || cls == kMxObject) {
      if (cls == kMxObject) {
        Tag class_name;
        if (!Next(b, have, declared, &pos, &class_name)) return;
      }
      Tag length;
      if (!Next(b, have, declared, &pos, &length)) return;
      if (length.type != kMiInt32 || length.size != 4) {
        Fail("struct field-name length is not a 4-byte miINT32 element");
      }
      if (length.data + 4 > have) return;
      const auto field_length = static_cast<int32_t>(U32(b + length.data));
      Tag names;
      if (!Next(b, have, declared, &pos, &names)) return;
      if (field_length <= 0 || names.size % field_length != 0) {
        Fail("struct field names of " + std::to_string(names.size) +
             " bytes are not a whole number of " + std::to_string(field_length) + "-byte names");
      }
      const int64_t fields = names.size / field_length;
      const int64_t rest = declared - pos;
      if (fields > 0 && numel > rest / kTagBytes / fields) {
        Fail("a struct of " + std::to_string(numel) + " elements x " + std::to_string(fields) +
             " fields in " + std::to_string(rest) + " bytes");
      }
      Children(b, have, declared, &pos, numel * fields, depth);
    } else if (cls == kMxSparse) {
      // ir, jc, pr (and pi): matio sizes them from their own tags, which Next() bounds.
    }
  }

  [[noreturn]] void Fail(const std::string& what) const {
    throw InputError(path_ + ": damaged MAT-file: " + what + " (variable " +
                     std::to_string(variable_) + " at byte " + std::to_string(offset_) + ")");
  }

  uint32_t U32(const uint8_t* p) const {
    uint32_t v;
    std::memcpy(&v, p, 4);
    return swap_ ? __builtin_bswap32(v) : v;
  }

 private:
  struct Tag {
    uint32_t type = 0;
    int64_t size = 0;  // bytes of data
    int64_t data = 0;  // offset of the data in the buffer
  };

  // Reads the tag at *pos (small-element format too) and moves *pos past the element (padded to
  // 8 bytes). False when the tag is beyond the bytes at hand. Throws when the element does not
  // fit in what is left of `declared`.
  bool Next(const uint8_t* b, int64_t have, int64_t declared, int64_t* pos, Tag* t) const {
    if (*pos + kTagBytes > declared) Fail("an element tag past the end of its variable");
    if (*pos + kTagBytes > have) return false;
    const uint32_t word = U32(b + *pos);
    if ((word >> 16) != 0) {  // small data element: size in the upper half, data in the tag
      t->type = word & 0xffffu;
      t->size = word >> 16;
      if (t->size > 4) Fail("a small data element of more than 4 bytes");
      t->data = *pos + 4;
      *pos += kTagBytes;
      return true;
    }
    t->type = word;
    t->size = U32(b + *pos + 4);
    t->data = *pos + kTagBytes;
    const int64_t padded = (t->size + 7) / 8 * 8;
    if (t->size > declared - t->data) {
      Fail("an element of " + std::to_string(t->size) + " bytes where " +
           std::to_string(declared - t->data) + " are left");
    }
    *pos = t->data + std::min(padded, declared - t->data);
    return true;
  }

  // `count` miMATRIX elements (the cells or struct fields) from *pos.
  void Children(const uint8_t* b, int64_t have, int64_t declared, int64_t* pos, int64_t count,
                int depth) {
    for (int64_t i = 0; i < count; ++i) {
      Tag child;
      if (!Next(b, have, declared, pos, &child)) return;
      if (child.type != kMiMatrix) Fail("a cell or struct field that is not an miMATRIX element");
      const int64_t child_have = std::max<int64_t>(0, std::min(child.size, have - child.data));
      Matrix(b + child.data, child_have, child.size, depth + 1);
    }
  }

  const std::string& path_;
  bool swap_;
  int variable_;
  int64_t offset_;
};

}  // namespace

void CheckMat5Structure(const std::string& path) {
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
  struct stat st {};
  if (!f || fstat(fileno(f.get()), &st) != 0) {
    throw InputError(path + ": cannot open: " + std::strerror(errno));
  }
  const int64_t file_size = st.st_size;
  uint8_t header[kMat5HeaderBytes];
  if (file_size < kMat5HeaderBytes ||
      std::fread(header, 1, sizeof(header), f.get()) != sizeof(header)) {
    throw InputError(path + ": damaged MAT-file: shorter than its 128-byte header");
  }
  // Bytes 126-127: "IM" when the file's byte order is the reader's (little-endian here).
  const bool swap = header[126] == 'M' && header[127] == 'I';
  int64_t offset = kMat5HeaderBytes;
  std::vector<uint8_t> buf;
  for (int variable = 1; offset + kTagBytes <= file_size; ++variable) {
    Mat5Checker check(path, swap, variable, offset);
    uint8_t tag[kTagBytes];
    if (std::fseek(f.get(), static_cast<long>(offset), SEEK_SET) != 0 ||
        std::fread(tag, 1, sizeof(tag), f.get()) != sizeof(tag)) {
      check.Fail("cannot read the element tag");
    }
    const uint32_t type = check.U32(tag);
    const int64_t size = check.U32(tag + 4);
    const int64_t left = file_size - offset - kTagBytes;
    if (size > left) {
      check.Fail("an element of " + std::to_string(size) + " bytes where the file has " +
                 std::to_string(left) + " left");
    }
    if (type == kMiMatrix) {
      buf.resize(static_cast<size_t>(std::min(size, kMat5InflatePrefix)));
      if (!buf.empty() && std::fread(buf.data(), 1, buf.size(), f.get()) != buf.size()) {
        check.Fail("cannot read the variable");
      }
      check.Matrix(buf.data(), static_cast<int64_t>(buf.size()), size, 0);
    } else if (type == kMiCompressed) {
      std::vector<uint8_t> in(static_cast<size_t>(std::min(size, kMat5InflatePrefix)));
      if (!in.empty() && std::fread(in.data(), 1, in.size(), f.get()) != in.size()) {
        check.Fail("cannot read the compressed variable");
      }
      buf.assign(static_cast<size_t>(kMat5InflatePrefix), 0);
      z_stream z{};
      if (inflateInit(&z) != Z_OK) check.Fail("zlib cannot start");
      z.next_in = in.data();
      z.avail_in = static_cast<uInt>(in.size());
      z.next_out = buf.data();
      z.avail_out = static_cast<uInt>(buf.size());
      const int rc = inflate(&z, Z_SYNC_FLUSH);
      const int64_t got = static_cast<int64_t>(z.total_out);
      inflateEnd(&z);
      if (rc != Z_OK && rc != Z_STREAM_END && rc != Z_BUF_ERROR) {
        check.Fail("a compressed variable that is not a zlib stream");
      }
      if (got < kTagBytes) check.Fail("a compressed variable without an element tag");
      const uint32_t inner_type = check.U32(buf.data());
      const int64_t inner_size = check.U32(buf.data() + 4);
      if (inner_type != kMiMatrix) check.Fail("a compressed element that is not an miMATRIX");
      if (inner_size > kMat5MaxDeflateRatio * size + kMat5InflatePrefix) {
        check.Fail("a compressed variable of " + std::to_string(size) + " bytes declaring " +
                   std::to_string(inner_size) + " bytes inflated");
      }
      check.Matrix(buf.data() + kTagBytes, std::min(inner_size, got - kTagBytes), inner_size, 0);
    }
    // Other top-level elements are skipped by matio as by this check.
    offset += kTagBytes + size;
  }
}

}  // namespace vibiso
