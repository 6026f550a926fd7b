#pragma once
// The cluster's schema in PostgreSQL, as the list of migrations that builds it
// (server/cluster/db/migrations.h): a replica passes it to migrate() at start.
#include <vector>

#include "server/cluster/db/migrations.h"

namespace specula::cluster {

const std::vector<Migration>& clusterMigrations();

}  // namespace specula::cluster
