// docs/CLI.md against the binary: every verb (each leaf of `sppnet --help`'s subcommands) has its section
// "## `sppnet VERB`", and the options its table lists are exactly the options `sppnet VERB --help` prints; the
// global options likewise under "## Global options". Also the README's promises: at most 100 lines, opening with
// the two commands; train's --help lists at most ten options before its Advanced heading.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "run_sppnet.h"

namespace sppnet::test {
namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The subcommand names a --help text lists, and the long options it prints (--help aside).
struct Help {
  std::vector<std::string> subcommands;
  std::set<std::string> options;
};

Help parse_help(const std::string& text) {
  Help h;
  bool in_subcommands = false;
  const std::regex option(R"(^  (?:-\w,)?(--[a-z0-9-]+))"), sub(R"(^  ([a-z0-9]+) )");
  for (const std::string& line : lines_of(text)) {
    if (!line.empty() && line[0] != ' ') in_subcommands = line == "Subcommands:";
    std::smatch m;
    if (in_subcommands && std::regex_search(line, m, sub)) h.subcommands.push_back(m[1]);
    if (!in_subcommands && std::regex_search(line, m, option) && m[1] != "--help") h.options.insert(m[1]);
  }
  return h;
}

void leaves(const std::string& verb, std::vector<std::string>& out) {
  const Help h = parse_help(sppnet(verb + " --help").output);
  if (h.subcommands.empty()) {
    out.push_back(verb);
    return;
  }
  for (const std::string& s : h.subcommands) leaves(verb.empty() ? s : verb + " " + s, out);
}

// The options of a section's tables: rows that start "| `--name" (or "| `-o, --name").
std::set<std::string> documented_options(const std::string& doc, const std::string& heading) {
  const std::size_t at = doc.find("\n" + heading + "\n");
  if (at == std::string::npos) return {"(no section)"};
  const std::size_t end = doc.find("\n## ", at + 1);
  const std::string section = doc.substr(at, end == std::string::npos ? std::string::npos : end - at);
  std::set<std::string> options;
  const std::regex row(R"(^\| `(?:-\w, )?(--[a-z0-9-]+))");
  for (const std::string& line : lines_of(section)) {
    std::smatch m;
    if (std::regex_search(line, m, row)) options.insert(m[1]);
  }
  return options;
}

std::string joined(const std::set<std::string>& s) {
  std::string t;
  for (const std::string& x : s) t += " " + x;
  return t;
}

TEST(CliDocs, EveryVerbAndOptionOfTheBinaryIsInDocsCliAndNothingElse) {
  const std::string doc = read_text(std::string(SPPNET_SOURCE_DIR) + "/docs/CLI.md");
  ASSERT_FALSE(doc.empty());
  std::vector<std::string> verbs;
  leaves("", verbs);
  ASSERT_GT(verbs.size(), 20u);
  std::set<std::string> headings;
  for (const std::string& verb : verbs) {
    const std::string heading = "## `sppnet " + verb + "`";
    headings.insert(heading);
    const std::set<std::string> help = parse_help(sppnet(verb + " --help").output).options;
    const std::set<std::string> documented = documented_options(doc, heading);
    std::set<std::string> missing, stale;
    for (const std::string& o : help)
      if (!documented.count(o)) missing.insert(o);
    for (const std::string& o : documented)
      if (!help.count(o)) stale.insert(o);
    EXPECT_TRUE(missing.empty() && stale.empty())
        << heading << ": --help has, the doc lacks:" << joined(missing) << "; the doc has, --help lacks:" << joined(stale);
  }
  const std::set<std::string> global = parse_help(sppnet("--help").output).options;
  EXPECT_EQ(documented_options(doc, "## Global options"), global);
  // No section of a verb the binary does not have.
  for (const std::string& line : lines_of(doc)) {
    if (line.rfind("## `sppnet ", 0) == 0) EXPECT_TRUE(headings.count(line)) << "a section of no verb: " << line;
  }
}

TEST(CliDocs, TheReadmeOpensWithTheTwoCommandsAndIsShort) {
  const std::vector<std::string> readme = lines_of(read_text(std::string(SPPNET_SOURCE_DIR) + "/README.md"));
  EXPECT_LE(readme.size(), 100u);
  std::string head;
  for (std::size_t i = 0; i < std::min<std::size_t>(12, readme.size()); ++i) head += readme[i] + "\n";
  EXPECT_NE(head.find("make demo"), std::string::npos) << head;
  EXPECT_NE(head.find("make test"), std::string::npos) << head;
}

TEST(CliDocs, TrainHelpListsAtMostTenOptionsBeforeTheAdvancedOnes) {
  const std::string help = sppnet("train --help").output;
  const std::size_t advanced = help.find("Advanced");
  ASSERT_NE(advanced, std::string::npos) << help;
  const std::set<std::string> before = parse_help(help.substr(0, advanced)).options;
  EXPECT_LE(before.size() + 1, 10u) << joined(before) << " (and --help)";
}

}  // namespace
}  // namespace sppnet::test
