// Model files (schema "vibiso.model", docs/hdf5-schema.md): what `vibiso identify` writes and
// the synthesis and replay stages read.
//
// Plain float64 datasets and attributes through files/hdf5_util.h, so h5py and MATLAB read them
// without vibiso. Matrix polynomials are stored side by side: alpha (q x p q) holds
// [alpha_1 alpha_2 ... alpha_p], beta (q x p m) holds [beta_1 ... beta_p] (h5py shapes). A q x m
// quantity per frequency or tap is a 2-D dataset with one column per channel pair, ordered
// output-major (column i m + j is output i from input j) and named "<output><-<input>".
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "vibiso/core/log.h"
#include "vibiso/core/signals.h"
#include "vibiso/core/state_space.h"
#include "vibiso/dsp/fir.h"
#include "vibiso/files/schemas.h"
#include "vibiso/ident/arx.h"
#include "vibiso/ident/identify.h"
#include "vibiso/ident/modes.h"

namespace vibiso {

inline constexpr const char* kModelSchemaName = kModelSchema.name;
inline constexpr int kModelSchemaVersion = kModelSchema.version;

// Writes the result atomically (temporary beside `path`, renamed when complete). `protect`
// lists input paths that must not be overwritten (OutputError if path is one of them).
void WriteModelFile(const IdentifyResult& result, const std::string& path,
                    const Provenance& provenance, const std::vector<std::string>& protect = {});

// What a later stage needs from a model file.
struct ModelFile {
  std::string path;
  std::string method;  // "clearbox", "okid", "frf", "n4sid"
  double fs = 0.0;
  std::vector<std::string> input_names, input_units, output_names, output_units;
  // clearbox
  std::optional<ArxModel> corrupted, disturbance_free;
  std::optional<StateSpace> reduced;     // disturbance-free model in real modal form
  std::optional<Signals> eta;            // disturbance effect, eq. (16)
  Eigen::Index eta_first_sample = 0;     // eta row j is log sample eta_first_sample + j
  std::vector<SensorTone> tones;         // fitted tones at the sensors
  Eigen::VectorXd tone_frequency_se_hz;  // standard error of each tone's frequency, Hz
  // Every mode of the corrupted A_p as written (both members of a complex pair), sorted by
  // frequency, with the disturbance flag applied; the damping threshold applied and the gap
  // rule's suggestion (NaN when there is no gap).
  std::vector<Mode> modes;
  double damping_threshold = std::nan("");
  double suggested_threshold = std::nan("");
  // okid or n4sid
  std::optional<StateSpace> state_space;  // its order n is state_space->A.rows()
  Eigen::MatrixXd observer_gain;
  // frf
  std::optional<FirModel> fir;
  // The trend identify removed from u and y (kNone, no channels, in files without
  // /preprocessing): a stage that runs the model on the raw log removes it first.
  Trend u_trend, y_trend;
  double highpass_hz =
      0.0;  // the zero-phase high-pass identify applied after detrending (0 = none)
  // --order auto's fit-vs-order table (per-candidate fits are the mean over outputs); absent
  // when the order was given.
  std::optional<OrderSelection> order_selection;
  double plant_spectral_radius = std::nan("");  // NaN in files that predate it
  // /evidence (ident/model_evidence.h): absent in files that predate it.
  std::optional<ModelEvidence> evidence;
  // /frequency_points (ident/frequency_points.h): absent unless identify estimated it.
  std::optional<FrequencyPointEstimate> frequency_points;
  Provenance provenance;
};

// Reads and checks a model file (schema name and version, shapes). Throws InputError naming
// the file and dataset at fault.
ModelFile ReadModelFile(const std::string& path);

}  // namespace vibiso
