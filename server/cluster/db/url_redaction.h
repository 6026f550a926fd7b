#pragma once
// Keeping a PostgreSQL password out of messages and logs. A database address is given as a URL
// (postgresql://user:password@host:port/db?...) or as libpq's key=value form (host=... password=...);
// either may carry a password, in the user part, as a `password` query parameter or as a
// `password=` keyword. redactUrl shows an address with every password replaced by ***, and
// scrubSecrets removes a password from text libpq wrote: its messages about a malformed address
// can quote the part they could not read.
#include <string>
#include <vector>

namespace specula::cluster {

inline constexpr const char* kRedacted = "***";

// The address with each password it carries replaced by ***; the rest as given.
std::string redactUrl(const std::string& url);

// Every password the address carries, as written and percent-decoded (no empty strings, no
// duplicates), for scrubSecrets.
std::vector<std::string> urlSecrets(const std::string& url);

// Why libpq would misread the password of this URL ("" when it would not): a '/' in a password
// written as is ends the host part for libpq, which then takes pieces of the password for the
// port or the database and quotes them in its messages, where scrubSecrets cannot recognise them.
std::string misreadPasswordProblem(const std::string& url);

// `text` with every occurrence of each secret replaced by ***.
std::string scrubSecrets(std::string text, const std::vector<std::string>& secrets);

}  // namespace specula::cluster
