// ibvs man [-o FILE]: the manual page ibvs(1), made from the same help text as
// --help (each subcommand's description, options and footer), so the two
// cannot drift. Hidden; the build writes it to ibvs.1 and cmake --install puts
// it under share/man/man1.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "commands.hpp"
#include "common.hpp"
#include "version.hpp"

namespace ibvs::app {

namespace {

/// Text for roff: backslashes and leading dots or quotes escaped.
std::string roff(const std::string& s) {
  std::string out;
  bool line_start = true;
  for (char c : s) {
    if (line_start && (c == '.' || c == '\'')) out += "\\&";
    if (c == '\\') out += "\\e";
    else if (c == '-') out += "\\-";
    else out += c;
    line_start = c == '\n';
  }
  return out;
}

std::string option_label(const CLI::Option& o) {
  if (o.get_positional() && !o.nonpositional()) return fmt::format("\\fI{}\\fR", roff(o.get_name(true)));
  std::string s;
  for (const auto& n : o.get_snames()) s += fmt::format("{}\\fB\\-{}\\fR", s.empty() ? "" : ", ", roff(n));
  for (const auto& n : o.get_lnames()) s += fmt::format("{}\\fB\\-\\-{}\\fR", s.empty() ? "" : ", ", roff(n));
  if (o.get_type_size_max() > 0 && !o.get_type_name().empty()) s += fmt::format(" \\fI{}\\fR", roff(o.get_type_name()));
  return s;
}

std::string section_of(const CLI::App& sub) {
  std::string s = fmt::format(".SS \"ibvs {}\"\n{}\n", sub.get_name(), roff(sub.get_description()));
  for (const CLI::Option* o : sub.get_options()) {
    if (o->get_group().empty()) continue;  // hidden
    s += fmt::format(".TP\n{}\n{}\n", option_label(*o), roff(o->get_description()));
  }
  if (const std::string footer = sub.get_footer(); !footer.empty())
    s += fmt::format(".PP\n.nf\n{}\n.fi\n", roff(footer));
  return s;
}

std::string man_page(const CLI::App& app) {
  std::string s = fmt::format(
      ".TH IBVS 1 \"\" \"ibvs {}\" \"User Commands\"\n"
      ".SH NAME\nibvs \\- image\\-based visual servoing experiments with online depth estimation\n"
      ".SH SYNOPSIS\n.B ibvs\n\\fISUBCOMMAND\\fR [\\fIOPTIONS\\fR] [\\fIARGUMENTS\\fR]\n"
      ".SH DESCRIPTION\n{}\n.PP\n"
      "A config is JSON: 3D points, camera intrinsics, initial and desired poses (cMo), the control law,\n"
      "the depth estimator and noise. \\fBibvs keys\\fR lists every key; \\fBibvs SUBCOMMAND \\-\\-help\\fR\n"
      "prints what follows for one subcommand.\n"
      ".SH SUBCOMMANDS\n",
      version(), roff(app.get_description()));
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App* a) { return !a->get_group().empty(); }))
    s += section_of(*sub);
  s += ".SH EXIT STATUS\n"
       ".TP\n0\ndone\n"
       ".TP\n2\nnothing was run: a bad command line, a bad config, a refused output folder\n"
       ".TP\n1\nthe run started and did not finish as asked: an I/O error, an interruption, every trial failed\n"
       ".SH ENVIRONMENT\n.TP\nNO_COLOR\nno colour in summaries and the live view\n"
       ".TP\nOMP_NUM_THREADS\nthe default thread count of mc and sweep\n"
       ".SH FILES\n.TP\nshare/ibvs/\nshipped configs, plot scripts and the JSON Schema of a config\n"
       ".SH SEE ALSO\nThe README and docs/ of the source tree: the config reference, file formats,\n"
       "estimators, Monte Carlo and clusters.\n";
  return s;
}

struct ManOptions {
  std::string out;
};

}  // namespace

void setup_man(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ManOptions>();
  CLI::App* sub = app.add_subcommand("man", "Print the manual page ibvs(1) in roff");
  sub->group("");  // hidden: for the build
  sub->add_option("-o,--output", o->out, "Write it to FILE instead of standard output");
  const CLI::App* root = &app;
  sub->callback([o, root, &exit_code] {
    exit_code = guarded([&] {
      const std::string page = man_page(*root);
      if (o->out.empty()) {
        oprint_text(page);
        return kOk;
      }
      errno = 0;
      std::FILE* f = std::fopen(o->out.c_str(), "wb");
      bool ok = f && std::fwrite(page.data(), 1, page.size(), f) == page.size();
      int err = errno;
      if (f && std::fclose(f) != 0 && ok) ok = false, err = errno;
      if (!ok) {
        eprint("ibvs man: cannot write {}: {}\n", o->out, std::strerror(err));
        return kFailure;
      }
      return kOk;
    });
  });
}

}  // namespace ibvs::app
