// Plots through gnuplot (Debian's gnuplot-nox), run as a child process.
#pragma once

#include <string>

#include "scadas/core/status.hpp"

namespace scadas::eval {

// True when `gnuplot` runs here and has a PNG terminal.
bool GnuplotAvailable();

// Writes `script` to DIR/NAME.gp preceded by the PNG terminal and output
// lines, and runs gnuplot on it to draw DIR/NAME.png. `script` reads its
// data from files in DIR (it runs with DIR as the working directory).
Status Plot(const std::string& dir, const std::string& name, const std::string& script,
            int width = 900, int height = 540);

}  // namespace scadas::eval
