// --help as a reference (issue 19, app/src/cli_help.cpp): every command, found by walking the
// "Subcommands:" of each help page from the root, shows one example whose flags are its own, and
// no flag with a unit in its name is shown as TEXT; flags the command requires say REQUIRED; a
// usage error is one line naming the flag, exit 2.
#include <gtest/gtest.h>

#include <regex>
#include <sstream>

#include "run_cli.hpp"

namespace rigtwin::test {
namespace {

std::vector<std::string> subcommands(const std::string& help) {
  std::vector<std::string> out;
  const auto at = help.find("\nSubcommands:\n");
  if (at == std::string::npos) return out;
  std::istringstream in(help.substr(at + 14));
  const std::regex line("^  ([a-z][a-z-]*) +.*");
  for (std::string l; std::getline(in, l);) {
    std::smatch m;
    if (std::regex_match(l, m, line)) out.push_back(m[1].str());
    else if (!l.empty() && l[0] != ' ') break;
  }
  return out;
}

TEST(CliHelp, EveryCommandHasAnExampleOfItsOwnFlagsAndTypedValues) {
  std::vector<std::vector<std::string>> todo{{}};
  int seen = 0;
  while (!todo.empty()) {
    const std::vector<std::string> path = todo.back();
    todo.pop_back();
    const CliResult r = run_cli(with(path, {"--help"}));
    std::string name;
    for (const auto& w : path) name += (name.empty() ? "" : " ") + w;
    ASSERT_EQ(r.exit_code, 0) << name << ": " << r.err;
    ++seen;
    for (const std::string& sub : subcommands(r.out)) todo.push_back(with(path, {sub}));
    const auto ex = r.out.find("\nExample:\n  rigtwin" + std::string(name.empty() ? "" : " ") + name);
    ASSERT_NE(ex, std::string::npos) << "`rigtwin " << name << " --help` shows no example:\n" << r.out;
    const std::string example = r.out.substr(ex + 11, r.out.find('\n', ex + 11) - ex - 11);
    // The example's flags are flags of the command it runs (a group's example runs one of its
    // subcommands): the leading lower-case words after "rigtwin" name that command.
    std::istringstream words(example);
    std::vector<std::string> target, flags;
    bool in_path = true;
    std::string w;
    words >> w;  // "rigtwin"
    while (words >> w) {
      if (w == "#") break;
      if (in_path && std::regex_match(w, std::regex("[a-z][a-z-]*"))) target.push_back(w);
      else in_path = false;
      if (w.rfind("--", 0) == 0) flags.push_back(w);
    }
    const CliResult target_help = run_cli(with(target, {"--help"}));
    ASSERT_EQ(target_help.exit_code, 0) << name << ": its example's command does not exist: " << example;
    for (const std::string& f : flags) {
      EXPECT_NE(target_help.out.find("  " + f + " "), std::string::npos)
          << name << ": example flag " << f << " is not a flag of its command: " << example;
    }
    std::istringstream lines(r.out);
    const std::regex untyped("^  (--[a-z0-9-]*-(mm|hz|s|g|um|pa|rpm)(-[xyz])?) TEXT.*");
    for (std::string l; std::getline(lines, l);) {
      std::smatch m;
      EXPECT_FALSE(std::regex_match(l, m, untyped)) << name << ": " << l;
    }
  }
  EXPECT_GE(seen, 39);  // the root, 13 commands and their subcommands (docs/install.md: man pages)
  const CliResult exp = run_cli({"experiment", "add", "--help"});
  EXPECT_NE(exp.out.find("--powder TEXT REQUIRED"), std::string::npos) << exp.out;
  EXPECT_NE(exp.out.find("--mass-g NUMBER REQUIRED"), std::string::npos) << exp.out;
}

TEST(CliHelp, UsageErrorsAreOneLineNamingTheFlag) {
  const CliResult missing = run_cli({"sweep", "--db", "/nonexistent/x.db"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("--powder"), std::string::npos) << missing.err;
  EXPECT_EQ(std::count(missing.err.begin(), missing.err.end(), '\n'), 1) << missing.err;
  const CliResult unknown = run_cli({"twin", "run", "--db", "/nonexistent/x.db", "--experiment", "1", "--no-such-flag"});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("--no-such-flag"), std::string::npos) << unknown.err;
  EXPECT_EQ(std::count(unknown.err.begin(), unknown.err.end(), '\n'), 1) << unknown.err;
}

}  // namespace
}  // namespace rigtwin::test
