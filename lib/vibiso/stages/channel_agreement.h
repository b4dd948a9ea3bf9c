// Channel names and units checked across the files of one run (a log against the model made
// from another log, a design against the log it is replayed on): a design made in V replayed on
// a log in mV would otherwise run and report nonsense (a "divergence" 1655 dB above the
// uncontrolled level). Used by `vibiso replay` and `vibiso synthesize`.
//
// Names must be equal channel by channel. Units must be equal, except that "" (unknown) matches
// anything; a mismatch is an InputError naming both files, the group and the channel, with the
// factor when the two units differ by an SI prefix ("mV" vs "V": 1e-3), unless allow_units
// (then one note per group). Scales ("y=1e-3,u=1") multiply a log's groups before the check.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace vibiso {

struct ChannelGroupRef {
  std::string file;   // for messages
  std::string group;  // "y (sensors)", "u (actuators)", "x (reference)"
  const std::vector<std::string>* names = nullptr;
  const std::vector<std::string>* units = nullptr;
};

// Throws InputError on a name mismatch, or a unit mismatch unless allow_units; then returns a
// note (empty when everything agrees). `flag` names the flag that allows units to differ.
std::string CheckChannelsAgree(const ChannelGroupRef& a, const ChannelGroupRef& b, bool allow_units,
                               const std::string& flag);

// 1e-3 for ("mV", "V") -- the factor that turns a value in unit a into unit b -- when the two
// differ only by an SI prefix (p n u m c k M G; "um" and "µm" alike); 0 otherwise.
double PrefixFactor(const std::string& a, const std::string& b);

// "y=1e-3,u=2" -> {{"y", 1e-3}, {"u", 2}}; groups y, u, x; factors finite and nonzero.
// UsageError naming `option` otherwise.
std::map<std::string, double> ParseUnitScales(const std::string& text, const std::string& option);

}  // namespace vibiso
