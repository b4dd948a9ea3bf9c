// Help text, usage errors and "did you mean" for the vibiso command line (cli.h).
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "cli.h"

namespace vibiso::cli {
namespace {

// Help wider than this is hard to read even on a wide terminal; narrower than kMinHelpWidth
// leaves no room for descriptions beside the option column.
constexpr size_t kMaxHelpWidth = 120;
constexpr size_t kMinHelpWidth = 60;
// The option column: "  --error-band-sections INT" and the like fit in it.
constexpr size_t kOptionColumn = 32;

// Breaks one line of help text at spaces so that no piece is longer than `width`; pieces after
// the first are indented to the line's description column (an option's description, a footer
// example's arguments).
void WrapLine(const std::string& line, size_t width, std::string& out) {
  if (line.size() <= width) {
    out += line + "\n";
    return;
  }
  const size_t lead = line.find_first_not_of(' ');
  size_t indent = lead == std::string::npos ? 0 : lead;
  // An option line: "  NAME TYPE" padded to the option column, then the description.
  if (lead == 2 && line.size() > kOptionColumn && line[kOptionColumn - 1] == ' ' &&
      line[kOptionColumn] != ' ') {
    indent = kOptionColumn;
  } else if (lead > 0 && lead < kOptionColumn) {
    indent = lead + 4;  // an example or a wrapped paragraph item
  }
  if (indent + 20 > width) indent = 4;
  std::string rest = line;
  bool first = true;
  while (true) {
    const size_t room = first ? width : width - indent;
    std::string piece = first ? rest : rest.substr(rest.find_first_not_of(' '));
    if (piece.size() <= room) {
      out += (first ? "" : std::string(indent, ' ')) + piece + "\n";
      return;
    }
    size_t cut = piece.rfind(' ', room);
    const size_t min_cut =
        first ? std::max<size_t>(indent, lead == std::string::npos ? 0 : lead) : 0;
    if (cut == std::string::npos || cut <= min_cut) cut = room;  // one long token: split it
    out += (first ? "" : std::string(indent, ' ')) + piece.substr(0, cut) + "\n";
    rest = piece.substr(cut);
    if (rest.find_first_not_of(' ') == std::string::npos) return;
    first = false;
  }
}

class HelpFormatter : public CLI::Formatter {
 public:
  explicit HelpFormatter(size_t width) : width_(width) {
    column_width(kOptionColumn);
    label("REQUIRED", "(required)");
  }

  std::string make_help(const CLI::App* app, std::string name,
                        CLI::AppFormatMode mode) const override {
    std::string text = CLI::Formatter::make_help(app, std::move(name), mode);
    if (mode == CLI::AppFormatMode::Sub) return text;
    std::string out;
    std::istringstream lines(text);
    std::string line;
    while (std::getline(lines, line)) WrapLine(line, width_, out);
    return out;
  }

  // The type and (required), without CLI11's "=DEFAULT": the default is shown once, at the end
  // of the description.
  std::string make_option_opts(const CLI::Option* opt) const override {
    std::string out;
    if (opt->get_type_size() != 0) {
      if (!opt->get_type_name().empty()) out += " " + opt->get_type_name();
      if (opt->get_expected_max() == CLI::detail::expected_max_vector_size) out += " ...";
      if (opt->get_required()) out += " (required)";
    }
    return out;
  }

  std::string make_option_desc(const CLI::Option* opt) const override {
    std::string desc = opt->get_description();
    if (!opt->get_default_str().empty()) desc += " [default: " + opt->get_default_str() + "]";
    return desc;
  }

 private:
  size_t width_;
};

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// Every name a user may type for the options of `app`: "--long" and "-s".
std::vector<std::string> OptionNames(const CLI::App* app) {
  std::vector<std::string> names;
  for (const CLI::Option* opt : app->get_options()) {
    if (opt->get_positional() && opt->get_lnames().empty() && opt->get_snames().empty()) continue;
    for (const std::string& l : opt->get_lnames()) names.push_back("--" + l);
    for (const std::string& s : opt->get_snames()) names.push_back("-" + s);
  }
  return names;
}

// The innermost subcommand the parse reached (`app` itself when none was selected).
const CLI::App* SelectedApp(const CLI::App& app) {
  const CLI::App* at = &app;
  while (true) {
    const std::vector<CLI::App*> sel = at->get_subcommands();
    if (sel.empty()) return at;
    at = sel.front();
  }
}

// "export signals": the subcommand names from the top, without the program's.
std::string CommandPath(const CLI::App* app) {
  std::string path;
  for (const CLI::App* a = app; a != nullptr && a->get_parent() != nullptr; a = a->get_parent()) {
    path = a->get_name() + (path.empty() ? "" : " ") + path;
  }
  return path;
}

}  // namespace

size_t HelpWidth() {
  if (isatty(STDOUT_FILENO)) {
    winsize ws{};
    if (ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) {
      return std::clamp<size_t>(ws.ws_col, kMinHelpWidth, kMaxHelpWidth);
    }
  }
  return kHelpWidthNotTerminal;
}

std::shared_ptr<CLI::FormatterBase> MakeHelpFormatter(size_t width) {
  return std::make_shared<HelpFormatter>(width);
}

void SetExamples(CLI::App* sub, const std::vector<std::string>& examples) {
  std::string footer = examples.size() == 1 ? "Example:" : "Examples:";
  for (const std::string& e : examples) footer += "\n  " + e;
  sub->footer(footer);
}

std::string ClosestName(const std::string& word, const std::vector<std::string>& names) {
  std::string best;
  size_t best_d = std::string::npos;
  for (const std::string& n : names) {
    const size_t d = EditDistance(word, n);
    if (d < best_d) {
      best_d = d;
      best = n;
    }
  }
  // A suggestion only when it is close: at most a third of the word changed (at least 1, at
  // most 3 edits), or the word is a prefix of the name.
  const size_t allowed = std::clamp<size_t>(word.size() / 3, 1, 3);
  if (best_d <= allowed) return best;
  for (const std::string& n : names) {
    if (word.size() >= 3 && n.compare(0, word.size(), word) == 0) return n;
  }
  return "";
}

void CheckSubcommandName(const CLI::App& app, const std::string& word) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands({})) {
    if (sub->get_group().empty()) continue;  // hidden
    if (sub->get_name() == word) return;
    names.push_back(sub->get_name());
  }
  for (const CLI::App* sub : app.get_subcommands({})) {
    if (sub->get_name() == word) return;  // a hidden one
  }
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  const std::string close = ClosestName(word, names);
  const std::string prefix = app.get_parent() ? CommandPath(&app) + ": " : "";  // "export: "
  if (!close.empty()) {
    throw UsageError(prefix + "unknown command '" + word + "'; did you mean '" + close +
                     "'? (commands: " + list + ")");
  }
  throw UsageError(prefix + "unknown command '" + word + "' (commands: " + list + ")");
}

std::string UsageErrorMessage(const CLI::ParseError& e, const CLI::App& app) {
  const CLI::App* at = SelectedApp(app);
  const std::string where = CommandPath(at);
  if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr) {
    const std::vector<std::string> extra = app.remaining(true);
    for (const std::string& word : extra) {
      if (word.size() < 2 || word[0] != '-') continue;
      const std::string name = word.substr(0, word.find('='));
      std::vector<std::string> names = OptionNames(at);
      if (at != &app) {
        for (const std::string& n : OptionNames(&app)) names.push_back(n);
      }
      const std::string close = ClosestName(name, names);
      return where + (where.empty() ? "" : ": ") + "unknown option '" + name + "'" +
             (close.empty() ? "" : "; did you mean '" + close + "'?");
    }
    if (!extra.empty()) {
      std::string words;
      for (const std::string& w : extra) words += (words.empty() ? "'" : " '") + w + "'";
      return where + (where.empty() ? "" : ": ") + "unexpected argument" +
             (extra.size() > 1 ? "s " : " ") + words + " (see vibiso " + where +
             (where.empty() ? "" : " ") + "--help)";
    }
  }
  std::string what = e.what();
  return (where.empty() ? "" : where + ": ") + what + " (see vibiso " + where +
         (where.empty() ? "" : " ") + "--help)";
}

}  // namespace vibiso::cli
