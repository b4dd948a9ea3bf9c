#include "vibiso/scenario/builtin_scenarios.h"

#include <utility>

#include "vibiso/core/error.h"

namespace vibiso {
namespace {

// The reasoning behind each number is in docs/scenarios.md ("Built-in scenarios").
const std::vector<std::pair<std::string, std::string>>& Texts() {
  static const std::vector<std::pair<std::string, std::string>> texts = {
      {"uqp-120hz", R"(name = "uqp-120hz"
summary = "UQP, 120 Hz shaker tone on the bus, low-level PRBS on the struts, drive reference"
description = "The default study's input (Agrawal & Chen 2004, section 4): a single 120 Hz tone from the bass shaker on the bus mockup while a +/-0.05 V PRBS on all six struts excites the plant for identification; the shaker drive is recorded as the reference for multiple-error LMS."
duration_s = 20.0
seed = 1
settle_s = 2.0

[plant]
name = "uqp"
fs_hz = 2000.0

[[disturbance.tones]]
frequency_hz = 120.0
amplitude = 20.0      # N, shaker coil force (AST-1B-4 peaks at 89 N)

[excitation]
type = "prbs"
amplitude = 0.05      # V, 0.5 % of the +/-10 V amplifier range
order = 12            # period 4095 samples = 2.05 s
clock_divider = 1

[reference]
type = "drive"
)"},
      {"uqp-varying", R"(name = "uqp-varying"
summary = "UQP, one shaker tone holding at 100 Hz, ramping to 140 Hz in 1 s, holding again"
description = "A rapidly varying disturbance frequency in the manner of Agrawal & Chen 2004, Fig. 6 (values chosen, not read from the figure): 100 Hz for 4 s, a linear 40 Hz/s ramp to 140 Hz, then 140 Hz. Phase is continuous. No excitation: the plant model comes from an identification run such as uqp-120hz. The shaker drive is recorded."
duration_s = 12.0
seed = 1
settle_s = 2.0

[plant]
name = "uqp"
fs_hz = 2000.0

[[disturbance.varying_tones]]
profile = [[0.0, 100.0], [4.0, 100.0], [5.0, 140.0]]   # [t s, f Hz]; holds 140 Hz after 5 s
amplitude = 20.0      # N

[reference]
type = "drive"
)"},
      {"uqp-five-tones", R"(name = "uqp-five-tones"
summary = "UQP, five constant shaker tones (60-150 Hz), whole periods in any 400-sample batch"
description = "Many time-invariant disturbance frequencies for the frequency-domain clear box (Agrawal & Chen 2004, Fig. 10). The frequencies are multiples of 5 Hz, so at fs = 2000 Hz every batch of N = 400 k samples (0.2 k s) holds a whole number of periods of all five and each tone falls on a DFT bin. The shaker forces rise with frequency (0.5 to 20 N, 36 N peak in all) so that each tone shows at the geophones at about the same level (~0.5 mV), as the bus-to-payload path falls off steeply above the suspension modes. Low-level PRBS on the struts for identification; the shaker drive is recorded."
duration_s = 20.0
seed = 1
settle_s = 2.0

[plant]
name = "uqp"
fs_hz = 2000.0

[[disturbance.tones]]
frequency_hz = 60.0
amplitude = 0.5       # N
phase_deg = 0.0
[[disturbance.tones]]
frequency_hz = 75.0
amplitude = 1.5
phase_deg = 72.0
[[disturbance.tones]]
frequency_hz = 95.0
amplitude = 4.0
phase_deg = 144.0
[[disturbance.tones]]
frequency_hz = 120.0
amplitude = 10.0
phase_deg = 216.0
[[disturbance.tones]]
frequency_hz = 150.0
amplitude = 20.0
phase_deg = 288.0

[excitation]
type = "prbs"
amplitude = 0.05
order = 12
clock_divider = 1

[reference]
type = "drive"
)"},
      {"naval-mount-60hz", R"(name = "naval-mount-60hz"
summary = "Naval mount, 60 Hz machinery imbalance + 2nd/3rd harmonics, tachometer reference"
description = "Hatonen et al. 2007 disturb the mount with d(t) = sin(2 pi 60 t). Here a machine on the raft turning at 3600 rpm makes it: a rotating imbalance of 15 N, vertical and lateral in quadrature, with 2nd and 3rd harmonics at 30 % and 10 % (about 1 V at the accelerometers, as the paper's unit sine). fs = 2400 Hz is the plant's rate, 40 samples per 60 Hz period, above its 800 Hz anti-aliasing filters. A once-per-revolution tachometer pulse is the reference; 0.05 V RMS white noise on the shakers (1 N RMS) excites the plant for identification."
duration_s = 20.0
seed = 1
settle_s = 2.0

[plant]
name = "naval-mount"
fs_hz = 2400.0

[[disturbance.harmonics]]   # vertical force F_z
fundamental_hz = 60.0
amplitudes = [15.0, 4.5, 1.5]   # N
phases_deg = [0.0, 30.0, 60.0]
source = 2
[[disturbance.harmonics]]   # lateral force F_y, 90 degrees behind: a rotating imbalance
fundamental_hz = 60.0
amplitudes = [15.0, 4.5, 1.5]   # N
phases_deg = [-90.0, -60.0, -30.0]
source = 1

[excitation]
type = "white"
rms = 0.05            # V, 1 N RMS per shaker; the limit is 1.5 V (30 N)

[reference]
type = "tachometer"
waveform = "pulse"
amplitude = 5.0       # V, TTL-like once-per-revolution pulse
duty = 0.1
)"},
      {"sdof-microgravity", R"(name = "sdof-microgravity"
summary = "Hampton et al. 1992 single mass, micro-g station tones 0.1-8.5 Hz + broadband, 20 min"
description = "Space-station base (wall) acceleration at about the level of the station's microgravity requirement (1.8 micro-g below 0.1 Hz, f x 18 micro-g above): tones at 0.1 Hz (low structural modes, 2 micro-g), 1 Hz (crew exercise, 30 micro-g), 3.2 Hz (structure, 50 micro-g) and 8.5 Hz (pumps and fans, 100 micro-g), plus 10 micro-g RMS broadband from 0.1 to 10 Hz (the vibratory range). The isolator's suspension resonance is near 0.05 Hz (a 20 s period) and so lightly damped (0.03 %) that it rings for hours: the record is 1200 s (60 periods) at a modest fs = 50 Hz (the band ends at 10 Hz), with no settle time. A small white current (10 uA RMS) excites the actuator for identification, and a station accelerometer records the wall acceleration (/x) for preview feedforward."
duration_s = 1200.0
seed = 1
settle_s = 0.0

[plant]
name = "sdof"
fs_hz = 50.0

[[disturbance.tones]]
frequency_hz = 0.1
amplitude = 2e-5      # m/s^2 (1 micro-g = 9.81e-6 m/s^2)
[[disturbance.tones]]
frequency_hz = 1.0
amplitude = 3e-4
phase_deg = 45.0
[[disturbance.tones]]
frequency_hz = 3.2
amplitude = 5e-4
phase_deg = 90.0
[[disturbance.tones]]
frequency_hz = 8.5
amplitude = 1e-3
phase_deg = 135.0

[[disturbance.noise]]
rms = 1e-4            # m/s^2
band_hz = [0.1, 10.0]

[excitation]
type = "white"
rms = 1e-5            # A: 0.22 mN RMS on the 45 kg experiment

[reference]
type = "drive"        # a station accelerometer on the wall: the preview signal of vibiso lqff
)"},
      {"random-mimo-small", R"(name = "random-mimo-small"
summary = "Small random MIMO plant (4 states, 2 in, 2 out), 50 Hz tone + noise, white excitation, 2 s"
description = "For tests and quick checks: a random stable plant, a tone and broadband noise on its one disturbance source, white excitation on both inputs, the drive recorded."
duration_s = 2.0
seed = 1
settle_s = 0.0

[plant]
name = "random-mimo"
fs_hz = 1000.0

[plant.parameters]
states = 4
inputs = 2
outputs = 2
disturbances = 1
seed = 7

[[disturbance.tones]]
frequency_hz = 50.0
amplitude = 1.0

[[disturbance.noise]]
rms = 0.1
band_hz = [5.0, 200.0]

[excitation]
type = "white"
rms = 0.1

[reference]
type = "drive"
)"},
      {"random-mimo-3x2", R"(name = "random-mimo-3x2"
summary = "Non-square random MIMO plant (6 states, 2 in, 3 out), 40 and 90 Hz tones, white excitation, 20 s"
description = "More sensors than actuators (Hatonen et al. 2007, Remark 1): a random stable 3-output, 2-input plant whose two disturbance sources each carry a tone (40 Hz on source 1, 90 Hz on source 2), so at each tone the disturbance at the three sensors has a part outside the range of the 3 x 2 plant response that no command can cancel: batch control converges to the least-squares residual (I - G G^+) d. White excitation on both inputs for identification; the drive is recorded."
duration_s = 20.0
seed = 1
settle_s = 0.5

[plant]
name = "random-mimo"
fs_hz = 1000.0

[plant.parameters]
states = 6
inputs = 2
outputs = 3
disturbances = 2
seed = 11

[[disturbance.tones]]
frequency_hz = 40.0
amplitude = 1.0
source = 1

[[disturbance.tones]]
frequency_hz = 90.0
amplitude = 1.0
source = 2

[excitation]
type = "white"
rms = 0.1

[reference]
type = "drive"
)"},
  };
  return texts;
}

}  // namespace

std::vector<std::string> BuiltinScenarioNames() {
  std::vector<std::string> names;
  for (const auto& [name, text] : Texts()) names.push_back(name);
  return names;
}

const std::string& BuiltinScenarioText(const std::string& name) {
  for (const auto& [n, text] : Texts()) {
    if (n == name) return text;
  }
  std::string valid;
  for (const auto& [n, text] : Texts()) valid += (valid.empty() ? "" : ", ") + n;
  throw UsageError("unknown scenario '" + name + "'; built-in scenarios: " + valid +
                   " (or give a .toml file)");
}

}  // namespace vibiso
