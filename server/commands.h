#pragma once
// The `specula` subcommands. Each returns the process exit code:
// 0 success, 1 runtime failure (I/O, render error), 2 bad scene or bad usage.

namespace specula::cli {

int runRender(int argc, char** argv);    // specula render SCENE.json -o OUT.png|OUT.exr ...
int runValidate(int argc, char** argv);  // specula validate SCENE.json [--assets-dir DIR]
int runServe(int argc, char** argv);     // specula serve [options]: the HTTP server (serve_config.h)
int runHealthcheck(int argc, char** argv);  // specula healthcheck [--host H] [--port P]: exit 0 if healthy

}  // namespace specula::cli
