// Security (issue 7): nothing listens unless asked (the tcp: source is a client); text from users,
// logs and scenes reaches SQLite only as bound values; file paths from scenes and source URIs are
// used as given — never run through a shell, never ~- or $-expanded; a database written by a
// newer rigtwin is refused, not "migrated" down. scripts/check-safety.sh is the static half.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "record_test_util.hpp"
#include "rigtwin/db/schema.hpp"

namespace rigtwin::test {
namespace {

using namespace std::chrono_literals;

/// Socket inodes the process holds (/proc/<pid>/fd -> "socket:[inode]").
std::set<std::string> socket_inodes(pid_t pid) {
  std::set<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/fd", ec)) {
    std::error_code ec2;
    const std::string target = std::filesystem::read_symlink(e.path(), ec2).string();
    if (target.starts_with("socket:[")) out.insert(target.substr(8, target.size() - 9));
  }
  return out;
}

/// Of `inodes`, those that are listening TCP sockets or bound UDP sockets (/proc/net/*).
std::vector<std::string> listening(const std::set<std::string>& inodes) {
  std::vector<std::string> out;
  for (const char* table : {"/proc/net/tcp", "/proc/net/tcp6", "/proc/net/udp", "/proc/net/udp6"}) {
    std::ifstream in(table);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      std::istringstream f(line);
      std::string sl, local, remote, st, queues, tr, retr, uid, timeout, inode;
      f >> sl >> local >> remote >> st >> queues >> tr >> retr >> uid >> timeout >> inode;
      const bool tcp = std::string(table).find("tcp") != std::string::npos;
      if (inodes.count(inode) && (!tcp || st == "0A")) out.push_back(std::string(table) + " " + local);
    }
  }
  return out;
}

TEST(Security, RecordingOpensNoListeningSocket) {
  TempDir dir;
  const auto dbfile = dir.path / "rig.db";
  // A virtual rig (no network at all) and a tcp: client that keeps reconnecting to a closed port.
  for (const std::string& source : {std::string("virtual:?table=top&duration_s=3&speed=1"),
                                    std::string("tcp:127.0.0.1:9?backoff_ms=20&backoff_max_ms=50")}) {
    const pid_t rec = spawn_rigtwin({"daq", "record", "--source", source, "--db", dbfile.string(), "--quiet"});
    std::set<std::string> seen;
    std::vector<std::string> listens;
    for (int i = 0; i < 20; ++i) {  // sample the process's sockets over a second
      std::this_thread::sleep_for(50ms);
      const auto s = socket_inodes(rec);
      seen.insert(s.begin(), s.end());
      const auto l = listening(s);
      listens.insert(listens.end(), l.begin(), l.end());
    }
    ::kill(rec, SIGTERM);
    wait_exit(rec);
    EXPECT_TRUE(listens.empty()) << source << ": listening on " << listens.front();
    if (source.starts_with("virtual")) {
      EXPECT_TRUE(seen.empty()) << "the virtual rig opened a socket";
    }
  }
}

TEST(Security, SqlSeesUserTextOnlyAsValues) {
  TempDir dir;
  const auto db = (dir.path / "lab.db").string();
  const std::string evil = "x'); DROP TABLE experiments; --";
  ASSERT_EQ(run_cli({"powder", "add", "--db", db, "--name", evil, "--material", "316L", "--psd", "mono",
                     "--diameter-um", "30"}).exit_code, 0);
  ASSERT_EQ(run_cli({"container", "add", "--db", db, "--name", "c", "--diameter-mm", "50", "--height-mm", "100"})
                .exit_code, 0);
  const auto add = run_cli({"experiment", "add", "--db", db, "--powder", evil, "--container", "c", "--mass-g", "500",
                            "--heights-before-mm", "52,52,52,52,52,52,52,52,52,52", "--heights-after-mm",
                            "46,46,46,46,46,46,46,46,46,46", "--note", evil, "--operator", "\"; DELETE FROM rigs; --",
                            "--json"});
  ASSERT_EQ(add.exit_code, 0) << add.err;
  const auto show = run_cli({"experiment", "show", "1", "--db", db, "--json"});
  ASSERT_EQ(show.exit_code, 0) << show.err;
  const auto j = nlohmann::json::parse(show.out);
  EXPECT_EQ(j["note"], evil);
  EXPECT_EQ(j["operator"], "\"; DELETE FROM rigs; --");
  // A log file whose name is SQL: recorded, the URI stored verbatim, every table still there.
  const auto log = generate_log(dir.path / "a'; DROP TABLE sensor_runs; --.csv", 0.2, 1000);
  const auto rec = run_cli({"daq", "record", "--source", "replay:" + log.file.string(), "--db", db, "--quiet"});
  ASSERT_EQ(rec.exit_code, 0) << rec.err;
  const auto runs = runs_of(db);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].source_uri, "replay:" + log.file.string());
  EXPECT_EQ(integrity_of(db), "ok");
  db::Connection conn(db, db::OpenMode::read_only);
  auto st = conn.prepare("SELECT (SELECT count(*) FROM experiments), (SELECT count(*) FROM rigs)");
  ASSERT_TRUE(st.step());
  EXPECT_EQ(st.column_int64(0), 1);
  EXPECT_GE(st.column_int64(1), 1);
}

TEST(Security, PathsFromUrisAndScenesAreTakenLiterallyNeverExpandedOrRun) {
  TempDir dir;
  const auto dbfile = dir.path / "rig.db";
  const auto marker = dir.path / "PWNED";
  // Shell syntax in a replay path: no shell ever sees it.
  auto r = run_cli({"daq", "record", "--source", "replay:$(touch PWNED)", "--db", dbfile.string()}, dir.path);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("$(touch PWNED)"), std::string::npos) << r.err;
  r = run_cli({"daq", "record", "--source", "replay:`touch PWNED`;touch PWNED", "--db", dbfile.string()}, dir.path);
  EXPECT_EQ(r.exit_code, 2);
  // "~" is a plain folder name, not $HOME: a file at ./~/run.csv is the one replayed.
  std::filesystem::create_directory(dir.path / "~");
  const auto log = generate_log(dir.path / "~" / "run.csv", 0.1, 1000);
  r = run_cli({"daq", "record", "--source", "replay:~/run.csv", "--db", dbfile.string(), "--json", "--quiet"},
              dir.path);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["samples"], log.rows());
  r = run_cli({"daq", "record", "--source", "replay:~/definitely-not-here.csv", "--db", dbfile.string()}, dir.path);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("~/definitely-not-here.csv"), std::string::npos) << r.err;
  // A scene's file references likewise: relative to the scene's folder, literally.
  const auto scene = dir.path / "scene.toml";
  for (const auto& [method, path] : {std::pair{"data_file", "$(touch PWNED)"}, std::pair{"checkpoint", "~/bed.ckpt"}}) {
    std::ofstream(scene) << "[[materials]]\nname = \"steel\"\ncatalogue = \"316L\"\n"
                            "[container]\ndiameter_m = 0.01\nheight_m = 0.02\n"
                            "[insertion]\nmethod = \"" << method << "\"\npath = \"" << path << "\"\n"
                            "[[stages]]\nkind = \"rest\"\nmax_time_s = 0.001\n";
    r = run_cli({"sim", "check", scene.string()}, dir.path);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find((dir.path / path).string()), std::string::npos) << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(marker)) << "something ran a shell";
}

TEST(Security, ADatabaseFromANewerSchemaIsRefusedByTheRecorderAndLeftAsItIs) {
  TempDir dir;
  const auto dbfile = dir.path / "rig.db";
  {
    db::Connection c(dbfile.string());
    c.exec("PRAGMA user_version = 99");
  }
  const auto r = run_cli({"daq", "record", "--source", "virtual:?channels=top.x&duration_s=0.1", "--db",
                          dbfile.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("newer"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("99"), std::string::npos) << r.err;
  db::Connection c(dbfile.string(), db::OpenMode::read_only);
  EXPECT_EQ(db::schema_version(c), 99);
  auto st = c.prepare("SELECT count(*) FROM sqlite_master");
  st.step();
  EXPECT_EQ(st.column_int64(0), 0);  // nothing created in it
}

}  // namespace
}  // namespace rigtwin::test
