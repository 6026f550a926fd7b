#pragma once
// The `specula` subcommands. Each returns the process exit code:
// 0 success, 1 runtime failure (I/O, render error), 2 bad scene or bad usage.

namespace specula::cli {

int runRender(int argc, char** argv);    // specula render SCENE.json -o OUT.png|OUT.exr ...
int runValidate(int argc, char** argv);  // specula validate SCENE.json [--assets-dir DIR]

}  // namespace specula::cli
