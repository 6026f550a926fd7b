#pragma once
// The limits every cluster connection sets on its own session, so that no replica can hold others
// up: a transaction left open by a client that stopped in the middle of it (a paused process, a
// frozen VM, a network cut) is ended by PostgreSQL after idle_in_transaction_session_timeout, which
// releases its row locks; and no statement waits for a lock longer than lock_timeout (it fails, and
// the piece goes back to its lease). Both are fractions of the lease, so a stuck replica's claims
// are free by the time its lease runs out.
#include <algorithm>
#include <string>

#include "server/cluster/db/pg.h"

namespace specula::cluster {

inline void setSessionLimits(PgConnection& conn, double leaseS) {
  const long idleMs = std::max(500L, long(leaseS * 500));  // half a lease
  const long lockMs = std::max(1000L, long(leaseS * 2000));
  conn.exec("SELECT set_config('idle_in_transaction_session_timeout', $1, false), set_config('lock_timeout', $2, false)",
            {std::to_string(idleMs), std::to_string(lockMs)});
}

}  // namespace specula::cluster
