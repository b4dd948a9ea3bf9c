// Feedforward files (schema "vibiso.ff", docs/hdf5-schema.md section 4): what `vibiso
// synthesize` and `vibiso lqff` write and `vibiso replay` and `vibiso report` read. The design
// itself is control/feedforward_design.h; this is its one writer and one reader.
#pragma once

#include <string>
#include <vector>

#include "vibiso/control/feedforward_design.h"
#include "vibiso/core/log.h"

namespace vibiso {

// Writes atomically (temporary beside `path`, renamed when complete); `protect` lists inputs
// that must not be overwritten (OutputError).
void WriteFeedforwardFile(const FeedforwardDesign& design, const std::string& path,
                          const Provenance& provenance,
                          const std::vector<std::string>& protect = {});
// Reads and checks (schema name and version, method, shapes). InputError naming file and item.
FeedforwardDesign ReadFeedforwardFile(const std::string& path);

}  // namespace vibiso
