#include "server/cluster/db/migrations.h"

#include <set>
#include <string>

namespace specula::cluster {

void checkMigrationList(const std::vector<Migration>& migrations) {
  int previous = 0;
  for (const Migration& m : migrations) {
    if (m.version <= previous)
      throw std::invalid_argument("migration versions must be positive and strictly increasing: " +
                                  std::to_string(m.version) + " follows " + std::to_string(previous));
    if (!m.name || !m.sql) throw std::invalid_argument("migration " + std::to_string(m.version) + " has no name or SQL");
    previous = m.version;
  }
}

SchemaTooNew::SchemaTooNew(int databaseVersion, int knownVersion)
    : std::runtime_error("database schema version " + std::to_string(databaseVersion) +
                         " is newer than this replica's " + std::to_string(knownVersion) + ": upgrade the replica"),
      databaseVersion_(databaseVersion),
      knownVersion_(knownVersion) {}

int migrate(PgConnection& conn, const std::vector<Migration>& migrations) {
  checkMigrationList(migrations);
  const int known = migrations.empty() ? 0 : migrations.back().version;
  return transaction(conn, [&](PgConnection& c) {
    // Waits here while another replica migrates; released at COMMIT or ROLLBACK.
    c.exec("SELECT pg_advisory_xact_lock($1::bigint)", {kMigrationLockKey});
    c.execScript(
        "CREATE TABLE IF NOT EXISTS specula_schema_migrations ("
        " version int PRIMARY KEY,"
        " name text NOT NULL,"
        " applied_at timestamptz NOT NULL DEFAULT now())");
    const PgResult recorded = c.exec("SELECT version FROM specula_schema_migrations ORDER BY version");
    std::set<int64_t> applied;
    for (int r = 0; r < recorded.rows(); ++r) applied.insert(recorded.int64(r, 0));
    if (!applied.empty() && *applied.rbegin() > known) throw SchemaTooNew(static_cast<int>(*applied.rbegin()), known);
    for (const Migration& m : migrations) {
      if (applied.count(m.version)) continue;
      try {
        c.execScript(m.sql);
      } catch (const PgError& e) {
        throw PgError("migration " + std::to_string(m.version) + " (" + m.name + ") failed: " + e.what(), e.sqlstate(),
                      e.connectionLost());
      }
      c.exec("INSERT INTO specula_schema_migrations (version, name) VALUES ($1::int, $2)", {m.version, m.name});
      applied.insert(m.version);
    }
    return applied.empty() ? 0 : static_cast<int>(*applied.rbegin());
  });
}

}  // namespace specula::cluster
