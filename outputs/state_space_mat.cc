#include "outputs/state_space_mat.h"

#include <matio.h>

#include <cstdio>
#include <memory>
#include <vector>

namespace adam {
namespace {

struct VariableDeleter {
  void operator()(matvar_t* variable) const { Mat_VarFree(variable); }
};
using Variable = std::unique_ptr<matvar_t, VariableDeleter>;

// A 1 x n char row (MATLAB's char array; the names are ASCII).
matvar_t* CharRow(const char* name, const std::string& text) {
  std::size_t dims[2] = {1, text.size()};
  return Mat_VarCreate(name, MAT_C_CHAR, MAT_T_UINT8, 2, dims, const_cast<char*>(text.data()), 0);
}

// Column-major, as MATLAB stores every matrix: Eigen's default.
matvar_t* Matrix(const char* name, const Eigen::MatrixXd& matrix) {
  std::size_t dims[2] = {static_cast<std::size_t>(matrix.rows()),
                         static_cast<std::size_t>(matrix.cols())};
  return Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims,
                       const_cast<double*>(matrix.data()), 0);
}

matvar_t* Scalar(const char* name, double value) {
  std::size_t dims[2] = {1, 1};
  return Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, &value, 0);
}

// An n x 1 cell array of char rows.
matvar_t* Cell(const char* name, const std::vector<std::string>& texts) {
  std::size_t dims[2] = {texts.size(), 1};
  matvar_t* cell = Mat_VarCreate(name, MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0);
  for (std::size_t i = 0; cell && i < texts.size(); ++i) {
    Mat_VarSetCell(cell, static_cast<int>(i), CharRow(nullptr, texts[i]));
  }
  return cell;
}

}  // namespace

void WriteStateSpaceMat(const std::string& path, const StateSpaceInfo& info,
                        const StateSpace& system, const UnitSystem& units) {
  system.CheckConsistent();
  mat_t* file = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
  if (!file) throw OutputError("cannot create " + path);
  std::vector<Variable> variables;
  variables.emplace_back(Matrix("A", system.A));
  variables.emplace_back(Matrix("B", system.B));
  variables.emplace_back(Matrix("C", system.C));
  variables.emplace_back(Matrix("D", system.D));
  variables.emplace_back(Cell("state_names", system.state_names));
  variables.emplace_back(Cell("input_names", system.input_names));
  variables.emplace_back(Cell("output_names", system.output_names));
  variables.emplace_back(Cell("state_units", info.state_units));
  variables.emplace_back(Cell("input_units", info.input_units));
  variables.emplace_back(Cell("output_units", info.output_units));
  variables.emplace_back(CharRow("fit", info.fit));
  variables.emplace_back(Scalar("velocity", info.velocity));
  variables.emplace_back(CharRow("velocity_unit", units.velocity()));
  variables.emplace_back(Scalar("density", info.density));
  variables.emplace_back(CharRow("density_unit", units.density()));
  variables.emplace_back(CharRow("time_unit", units.time));
  bool written = true;
  for (const Variable& variable : variables) {
    written = written && variable && Mat_VarWrite(file, variable.get(), MAT_COMPRESSION_NONE) == 0;
  }
  written = Mat_Close(file) == 0 && written;
  if (!written) {
    std::remove(path.c_str());
    throw OutputError("cannot write " + path);
  }
}

}  // namespace adam
