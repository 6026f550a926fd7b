#pragma once
// The catalogue of problem types: every `type` the HTTP API answers with is one of these
// (kProblemTypeBase + slug), with its usual status and its title. The factories in api/problem.h
// take status and title from here, so a type outside the list cannot be made; the OpenAPI enum of
// problem types is this list (problemSlugs()).
#include <string>
#include <string_view>
#include <vector>

namespace specula::api {

struct ProblemType {
  const char* slug;
  int status;  // the status it is answered with (the catch-alls keep the response's own)
  const char* title;
};

const std::vector<ProblemType>& problemTypes();
std::vector<std::string> problemSlugs();
// The entry for `slug`; throws std::logic_error when it is not in the catalogue.
const ProblemType& problemType(std::string_view slug);

}  // namespace specula::api
