#pragma once
// Versioned schema migrations. Each replica carries the list of every change to the cluster's
// schema (server/cluster/db/schema.cpp), numbered from 1 in the order they were written, and at start
// brings the database up to date: migrate() applies the ones the database has not recorded yet,
// in order, and records each in specula_schema_migrations. A migration is never edited once
// released; a change is a new migration with the next number.
//
// Everything happens in one transaction that first takes a transaction-level advisory lock (a
// fixed key, kMigrationLockKey), so replicas starting at once take turns: the first applies, the
// others wait, then find everything recorded. A failing migration rolls the whole run back.
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "server/cluster/db/pg.h"

namespace specula::cluster {

struct Migration {
  int version;      // 1, 2, 3 ...: strictly increasing along the list
  const char* name;  // a few words, recorded with the version
  const char* sql;   // one or more statements
};

// The advisory lock migrate() holds: "specmigr" in ASCII. Other uses of advisory locks in the
// database must pick other keys.
inline constexpr int64_t kMigrationLockKey = 0x737065636d696772;

// The database holds a schema version this replica does not know: it was migrated by a newer
// release, and this one must not run against it.
class SchemaTooNew : public std::runtime_error {
 public:
  SchemaTooNew(int databaseVersion, int knownVersion);
  int databaseVersion() const { return databaseVersion_; }
  int knownVersion() const { return knownVersion_; }

 private:
  int databaseVersion_, knownVersion_;
};

// Throws std::invalid_argument unless the versions are positive and strictly increasing and
// every migration has a name and SQL (migrate() checks this first).
void checkMigrationList(const std::vector<Migration>& migrations);

// Applies what is missing and returns the schema version (the highest version recorded; 0 for
// an empty list on an empty database). Throws SchemaTooNew, std::invalid_argument for a list
// that checkMigrationList refuses, and PgError (everything rolled back).
int migrate(PgConnection& conn, const std::vector<Migration>& migrations);

}  // namespace specula::cluster
