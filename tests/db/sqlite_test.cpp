// Connection / Statement / Transaction: the RAII wrappers over the SQLite C API.
#include "rigtwin/db/sqlite.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/stat.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "temp_dir.hpp"

using namespace rigtwin::db;
using rigtwin::test::DbTempDir;

namespace {

std::int64_t count(Connection& db, const char* table) {
  Statement st = db.prepare(std::string("SELECT count(*) FROM ") + table);
  st.step();
  return st.column_int64(0);
}

}  // namespace

TEST(Sqlite, BindsByIndexAndNameAndReadsBackEveryType) {
  Connection db(":memory:");
  db.exec("CREATE TABLE t (i INTEGER, r REAL, s TEXT, b BLOB, n REAL)");
  Statement ins = db.prepare("INSERT INTO t VALUES (:i, :r, :s, ?4, ?5)");
  const unsigned char bytes[] = {0, 1, 2, 255};
  ins.bind(":i", std::int64_t{9007199254740993}).bind(":r", -0.125).bind(":s", std::string("x'); DROP TABLE t;--"));
  ins.bind_blob(4, bytes).bind_null(5);
  ins.run();
  EXPECT_EQ(db.changes(), 1);
  Statement q = db.prepare("SELECT i, r, s, b, n FROM t");
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.column_int64(0), 9007199254740993);  // 2^53 + 1: exact in an INTEGER column
  EXPECT_EQ(q.column_double(1), -0.125);
  EXPECT_EQ(q.column_text(2), "x'); DROP TABLE t;--");  // a bound value is data, never SQL
  const auto blob = q.column_blob(3);
  ASSERT_EQ(blob.size(), 4u);
  EXPECT_EQ(blob[3], 255);
  EXPECT_TRUE(q.is_null(4));
  EXPECT_FALSE(q.column_optional_double(4).has_value());
  EXPECT_FALSE(q.step());
}

TEST(Sqlite, ResetAllowsReuseOfAPreparedStatement) {
  Connection db(":memory:");
  db.exec("CREATE TABLE t (v INTEGER)");
  Statement ins = db.prepare("INSERT INTO t VALUES (?)");
  for (int i = 0; i < 5; ++i) ins.bind(1, i).run();
  EXPECT_EQ(count(db, "t"), 5);
}

TEST(Sqlite, BadSqlThrowsErrorWithCodeAndFile) {
  Connection db(":memory:");
  try {
    (void)db.prepare("SELEKT 1");
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_EQ(e.primary_code(), SQLITE_ERROR);
    EXPECT_EQ(e.file(), ":memory:");
    EXPECT_NE(std::string(e.what()).find("SELEKT"), std::string::npos);
  }
}

TEST(Sqlite, UnknownParameterNameThrows) {
  Connection db(":memory:");
  Statement st = db.prepare("SELECT :a");
  EXPECT_THROW(st.bind(":b", 1.0), Error);
}

TEST(Sqlite, FileDatabaseIsWalWithForeignKeysOn) {
  DbTempDir dir;
  Connection db(dir.file());
  Statement jm = db.prepare("PRAGMA journal_mode");
  ASSERT_TRUE(jm.step());
  EXPECT_EQ(jm.column_text(0), "wal");
  Statement fk = db.prepare("PRAGMA foreign_keys");
  ASSERT_TRUE(fk.step());
  EXPECT_EQ(fk.column_int64(0), 1);
}

TEST(Sqlite, MissingFileIsReportedNotCreated) {
  DbTempDir dir;
  const auto file = dir.file("absent.db");
  try {
    Connection db(file, OpenMode::read_write);
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), file);
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Connection(file, OpenMode::read_only), Error);
  EXPECT_FALSE(std::filesystem::exists(file));
}

TEST(Sqlite, ReadOnlyFileIsRefusedForWritingButReadable) {
  DbTempDir dir;
  const auto file = dir.file();
  {
    Connection db(file);
    db.exec("CREATE TABLE t (v INTEGER); INSERT INTO t VALUES (1);");
  }
  ASSERT_EQ(::chmod(file.c_str(), 0444), 0);
  try {
    Connection db(file, OpenMode::read_write);
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_EQ(e.primary_code(), SQLITE_READONLY);
    EXPECT_NE(std::string(e.what()).find("read-only"), std::string::npos) << e.what();
  }
  Connection ro(file, OpenMode::read_only);
  EXPECT_EQ(count(ro, "t"), 1);
}

TEST(Sqlite, NonDatabaseFileIsRefusedAtOpen) {
  DbTempDir dir;
  const auto file = dir.file("notes.txt");
  std::ofstream(file) << "this is not an SQLite database, just some text long enough to fill a header ..........";
  try {
    Connection db(file);
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_EQ(e.primary_code(), SQLITE_NOTADB);
    EXPECT_NE(std::string(e.what()).find("not an SQLite database"), std::string::npos) << e.what();
  }
}

TEST(Sqlite, LockedDatabaseGivesBusyErrorAfterTheTimeout) {
  DbTempDir dir;
  Connection a(dir.file());
  a.exec("CREATE TABLE t (v INTEGER)");
  Connection b(dir.file(), OpenMode::read_write, /*busy_timeout_ms=*/20);
  Transaction hold(a);
  try {
    Transaction second(b);
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_EQ(e.primary_code(), SQLITE_BUSY);
    EXPECT_NE(std::string(e.what()).find("locked"), std::string::npos) << e.what();
  }
}

TEST(Transaction, RollsBackInTheDestructorUnlessCommitted) {
  Connection db(":memory:");
  db.exec("CREATE TABLE t (v INTEGER)");
  {
    Transaction tx(db);
    db.exec("INSERT INTO t VALUES (1)");
  }
  EXPECT_EQ(count(db, "t"), 0);
  {
    Transaction tx(db);
    db.exec("INSERT INTO t VALUES (2)");
    tx.commit();
  }
  EXPECT_EQ(count(db, "t"), 1);
}

TEST(Transaction, RollsBackWhenAnExceptionUnwinds) {
  Connection db(":memory:");
  db.exec("CREATE TABLE t (v INTEGER NOT NULL)");
  try {
    Transaction tx(db);
    db.exec("INSERT INTO t VALUES (1)");
    db.exec("INSERT INTO t VALUES (NULL)");  // constraint -> throws
    tx.commit();
  } catch (const Error& e) {
    EXPECT_EQ(e.primary_code(), SQLITE_CONSTRAINT);
  }
  EXPECT_EQ(count(db, "t"), 0);
}

TEST(Transaction, NestedBecomesASavepointOfTheOuter) {
  Connection db(":memory:");
  db.exec("CREATE TABLE t (v INTEGER)");
  {
    Transaction outer(db);
    {
      Transaction inner(db);
      db.exec("INSERT INTO t VALUES (1)");
      inner.commit();
    }
    {
      Transaction inner(db);
      db.exec("INSERT INTO t VALUES (2)");
    }  // rolled back alone
    EXPECT_EQ(count(db, "t"), 1);
  }  // outer rolls back everything
  EXPECT_EQ(count(db, "t"), 0);
}
