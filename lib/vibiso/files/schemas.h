// The schema names and versions of every vibiso file kind (docs/hdf5-schema.md), in one place
// so `vibiso info` knows them all without linking the modules that write them.
#pragma once

namespace vibiso {

struct SchemaId {
  const char* name;
  int version;  // the newest version this vibiso reads and writes
};

inline constexpr SchemaId kLogSchema{"vibiso.log", 1};
inline constexpr SchemaId kModelSchema{"vibiso.model", 1};

inline constexpr SchemaId kFeedforwardSchema{"vibiso.ff", 1};
inline constexpr SchemaId kReplaySchema{"vibiso.replay", 1};
inline constexpr SchemaId kKnownSchemaIds[] = {kLogSchema, kModelSchema, kFeedforwardSchema,
                                               kReplaySchema};

}  // namespace vibiso
