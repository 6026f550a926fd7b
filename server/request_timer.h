#pragma once
// How long the request being answered on this thread has taken: started before routing, read
// once its response is written (httplib answers a request on one thread).
namespace specula::server {

void markRequestStart();
double takeRequestSeconds();  // since markRequestStart(), then unset; 0 when it was never marked

}  // namespace specula::server
