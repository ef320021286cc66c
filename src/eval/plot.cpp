#include "plot.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace scadas::eval {
namespace fs = std::filesystem;

namespace {

// Quotes for /bin/sh.
std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// pngcairo draws anti-aliased text; plain png (libgd) is the fallback.
const char* Terminal() {
  static const char* term = [] {
    int rc = std::system("echo 'set terminal pngcairo' | gnuplot >/dev/null 2>&1");
    return rc == 0 ? "pngcairo" : "png";
  }();
  return term;
}

}  // namespace

bool GnuplotAvailable() {
  static const bool ok = std::system("gnuplot --version >/dev/null 2>&1") == 0;
  return ok;
}

Status Plot(const std::string& dir, const std::string& name, const std::string& script, int width,
            int height) {
  if (!GnuplotAvailable())
    return Status::NotFound("gnuplot not found (apt-get install gnuplot-nox)");
  fs::path gp = fs::path(dir) / (name + ".gp");
  {
    std::ofstream out(gp);
    out << "set terminal " << Terminal() << " size " << width << "," << height
        << " font 'sans,11' noenhanced\n"
        << "set output '" << name << ".png'\n"
        << script << "\n";
    if (!out) return Status::IOError("cannot write " + gp.string());
  }
  std::string cmd =
      "cd " + Quote(dir) + " && gnuplot " + Quote(name + ".gp") + " 2>" + Quote(name + ".gp.log");
  if (std::system(cmd.c_str()) != 0) {
    return Status::Internal("gnuplot failed on " + gp.string() + " (see " + name + ".gp.log)");
  }
  std::error_code ec;
  fs::remove(fs::path(dir) / (name + ".gp.log"), ec);
  if (fs::file_size(fs::path(dir) / (name + ".png"), ec) == 0 || ec) {
    return Status::Internal("gnuplot drew nothing for " + name + ".png");
  }
  return Status::Ok();
}

}  // namespace scadas::eval
