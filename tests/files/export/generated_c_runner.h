// Runs generated controller C (files/export/controller_c.h) on a record: writes PREFIX.h,
// PREFIX.c and a driver into a scratch directory, compiles them with the project's C compiler
// (VIBISO_C_COMPILER, CMake's CMAKE_C_COMPILER) under -std=c99 -Wall -Wextra -Werror -pedantic,
// runs the program and reads back the commands. Shared by tests/files/export and tests/stages.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "test_util.h"
#include "vibiso/files/export/controller_c.h"

#ifndef VIBISO_C_COMPILER
#define VIBISO_C_COMPILER "cc"
#endif

namespace vibiso::testing {

// What one closed loop run gives a controller and gets from it.
struct ControllerRecord {
  Eigen::MatrixXd x, y, u_applied, u;  // N x r, N x q, N x m, N x m (the library's commands)
};

// Reads x, y, u_applied for each sample from in.bin (doubles), writes u (doubles) to out.bin.
inline std::string GeneratedCDriver(const std::string& p) {
  std::string up = p;
  for (char& ch : up) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  std::ostringstream d;
  d << "#include <stdio.h>\n#include \"" << p << ".h\"\n"
    << "int main(void) {\n"
    << "  static " << p << "_state s;\n"
    << "  " << p << "_real x[" << up << "_REFERENCES + 1], y[" << up << "_SENSORS], ua[" << up
    << "_ACTUATORS], u[" << up << "_ACTUATORS];\n"
    << "  double v;\n  int i;\n"
    << "  FILE* in = fopen(\"in.bin\", \"rb\");\n  FILE* out = fopen(\"out.bin\", \"wb\");\n"
    << "  if (!in || !out) return 2;\n"
    << "  " << p << "_init(&s);\n"
    << "  for (;;) {\n"
    << "    for (i = 0; i < " << up << "_REFERENCES; ++i) {\n"
    << "      if (fread(&v, sizeof v, 1, in) != 1) goto done;\n      x[i] = (" << p
    << "_real)v;\n    }\n"
    << "    for (i = 0; i < " << up << "_SENSORS; ++i) {\n"
    << "      if (fread(&v, sizeof v, 1, in) != 1) goto done;\n      y[i] = (" << p
    << "_real)v;\n    }\n"
    << "    for (i = 0; i < " << up << "_ACTUATORS; ++i) {\n"
    << "      if (fread(&v, sizeof v, 1, in) != 1) goto done;\n      ua[i] = (" << p
    << "_real)v;\n    }\n"
    << "    " << p << "_command(&s, x, u);\n"
    << "    for (i = 0; i < " << up << "_ACTUATORS; ++i) {\n"
    << "      v = (double)u[i];\n      fwrite(&v, sizeof v, 1, out);\n    }\n"
    << "    " << p << "_observe(&s, y, ua);\n"
    << "  }\ndone:\n  fclose(in);\n  fclose(out);\n  return 0;\n}\n";
  return d.str();
}

inline void WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

// Compiles the generated code with the driver and runs it on the record; the commands, N x m.
// An empty matrix (and a test failure) when the compiler or the program fails.
inline Eigen::MatrixXd RunGenerated(const GeneratedC& g, const std::string& prefix,
                                    const ControllerRecord& r) {
  ScratchDir dir;
  WriteTextFile(dir.File(prefix + ".h"), g.header);
  WriteTextFile(dir.File(prefix + ".c"), g.source);
  WriteTextFile(dir.File("driver.c"), GeneratedCDriver(prefix));
  {
    std::ofstream in(dir.File("in.bin"), std::ios::binary);
    for (Eigen::Index k = 0; k < r.y.rows(); ++k) {
      auto put = [&in](double v) { in.write(reinterpret_cast<const char*>(&v), sizeof v); };
      for (Eigen::Index i = 0; i < r.x.cols(); ++i) put(r.x(k, i));
      for (Eigen::Index i = 0; i < r.y.cols(); ++i) put(r.y(k, i));
      for (Eigen::Index i = 0; i < r.u_applied.cols(); ++i) put(r.u_applied(k, i));
    }
  }
  const std::string d = dir.path().string();
  const std::string compile = std::string("cd '") + d + "' && " + VIBISO_C_COMPILER +
                              " -std=c99 -Wall -Wextra -Werror -pedantic -O2 -o run driver.c " +
                              prefix + ".c -lm > cc.log 2>&1";
  if (std::system(compile.c_str()) != 0) {
    std::ifstream log(dir.File("cc.log"));
    std::stringstream text;
    text << log.rdbuf();
    ADD_FAILURE() << "the generated C does not compile:\n" << text.str();
    return {};
  }
  if (std::system((std::string("cd '") + d + "' && ./run").c_str()) != 0) {
    ADD_FAILURE() << "the generated program failed";
    return {};
  }
  std::ifstream out(dir.File("out.bin"), std::ios::binary);
  Eigen::MatrixXd u = Eigen::MatrixXd::Zero(r.u.rows(), r.u.cols());
  for (Eigen::Index k = 0; k < u.rows(); ++k) {
    for (Eigen::Index a = 0; a < u.cols(); ++a) {
      double v = 0.0;
      out.read(reinterpret_cast<char*>(&v), sizeof v);
      u(k, a) = v;
    }
  }
  if (!out) ADD_FAILURE() << "the generated program wrote too few commands";
  return u;
}

// Largest |u_c - u_lib| relative to max |u_lib| (the tests assert that this is not zero).
inline double Disagreement(const Eigen::MatrixXd& c, const Eigen::MatrixXd& lib) {
  if (c.size() == 0) return INFINITY;
  return (c - lib).cwiseAbs().maxCoeff() / lib.cwiseAbs().maxCoeff();
}

}  // namespace vibiso::testing
