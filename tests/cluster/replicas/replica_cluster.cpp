#include "cluster/replicas/replica_cluster.h"

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace specula::test {

void ReplicaCluster::SetUp() {
  PostgresSuite::SetUp();
  if (IsSkipped() || HasFatalFailure()) return;
  url_ = freshDatabase();
}

std::unique_ptr<ServerProcess> ReplicaCluster::replica(const std::vector<std::string>& extra) {
  std::vector<std::string> args{"--cluster", url_, "--lease-seconds", std::to_string(int(kLeaseS)), "--assets-dir",
                                std::string(SPECULA_SOURCE_DIR) + "/scenes"};
  args.insert(args.end(), extra.begin(), extra.end());
  return std::make_unique<ServerProcess>(ServerOptions(args));
}

std::vector<std::unique_ptr<ServerProcess>> ReplicaCluster::replicas(int n, const std::vector<std::string>& extra) {
  std::vector<std::unique_ptr<ServerProcess>> out;
  for (int i = 0; i < n; ++i) out.push_back(replica(extra));
  return out;
}

std::string bundledScene(const std::string& name, int spp, const std::string& format) {
  std::ifstream in(std::string(SPECULA_SOURCE_DIR) + "/scenes/" + name);
  nlohmann::ordered_json doc = nlohmann::ordered_json::parse(in);
  doc["render"]["spp"] = spp;
  if (!format.empty()) doc["image"]["format"] = format;
  return doc.dump();
}

std::string oneNodeRender(const std::string& scene, const std::string& format) {
  const TempDir dir("one-node");
  const std::string in = (dir.path() / "scene.json").string(), out = (dir.path() / ("image." + format)).string();
  std::ofstream(in) << scene;
  const CommandResult r = runSpecula(
      {"render", in, "-o", out, "--threads", "2", "--assets-dir", std::string(SPECULA_SOURCE_DIR) + "/scenes"});
  if (r.code != 0) throw std::runtime_error("specula render failed: " + r.output);
  std::ifstream img(out, std::ios::binary);
  std::stringstream s;
  s << img.rdbuf();
  return s.str();
}

pid_t replicaPid(const std::string& replicaId) {
  const size_t last = replicaId.rfind('-');
  if (last == std::string::npos || last == 0) return -1;
  const size_t before = replicaId.rfind('-', last - 1);
  if (before == std::string::npos) return -1;
  try {
    return pid_t(std::stol(replicaId.substr(before + 1, last - before - 1)));
  } catch (const std::exception&) {
    return -1;
  }
}

double metric(const ServerProcess& replica, const std::string& name) {
  const auto res = replica.client()->Get("/metrics");
  if (!res || res->status != 200) return -1;
  std::istringstream in(res->body);
  for (std::string line; std::getline(in, line);)
    if (line.rfind(name + " ", 0) == 0) return std::stod(line.substr(name.size() + 1));
  return -1;
}

}  // namespace specula::test
