#pragma once
// The closed tables of the scene format's "type" keys (objects, lights, textures): a table pairs
// each type name with the parser that reads the rest of the JSON object, and lookupType picks the
// parser a "type" key names.
#include <string>
#include <utility>
#include <vector>

#include "api/did_you_mean.h"
#include "api/json_reader.h"
#include "api/json_values.h"

namespace specula::api {

template <class Parser>
using TypeTable = std::vector<std::pair<std::string, Parser>>;

// The parser named by the required "type" key of `r`, or null with the problem reported: the key
// missing or not a string, or a name not in the table (then the message lists the table's names).
// `what` names the set in that message: "unknown <what> type ...".
template <class Parser>
Parser lookupType(ObjectReader& r, const TypeTable<Parser>& table, const char* what) {
  auto typeNode = r.require("type");
  if (!typeNode) return nullptr;
  auto type = readString(*typeNode);
  if (!type) return nullptr;
  std::vector<std::string> names;
  for (const auto& [name, parser] : table) {
    if (name == *type) return parser;
    names.push_back(name);
  }
  typeNode->fail("unknown " + std::string(what) + " type " + quote(*type) + " (expected one of: " +
                 joinNames(names) + ")");
  return nullptr;
}

}  // namespace specula::api
