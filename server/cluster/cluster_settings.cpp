#include "server/cluster/cluster_settings.h"

#include <unistd.h>

#include <cstdio>
#include <random>

namespace specula::cluster {

std::string newReplicaId() {
  char host[256] = "host";
  gethostname(host, sizeof host - 1);
  std::random_device device;
  char id[320];
  std::snprintf(id, sizeof id, "%s-%d-%08x", host, int(getpid()), unsigned(device()));
  return id;
}

}  // namespace specula::cluster
