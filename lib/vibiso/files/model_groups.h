// HDF5 groups for the model types that more than one file kind stores (the model file and the
// feedforward file): an ARX model and a MIMO FIR model. Layout (docs/hdf5-schema.md):
//
//   ARX group: alpha (q x p q) = [alpha_1 ... alpha_p], beta (q x p m) = [beta_1 ... beta_p],
//              attributes order, dt, description.
//   FIR group: taps (J x q m), row j = G_j flattened output-major (column i m + k is output i
//              from input k, named "<output><-<input>"), truncation_error (q x m), attributes dt,
//              filled_bins, description.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "vibiso/dsp/fir.h"
#include "vibiso/files/hdf5_util.h"
#include "vibiso/ident/arx.h"

namespace vibiso {

// [M_1 M_2 ... M_p] side by side (rows x p cols), the layout of alpha, beta and Markov
// parameters in the files.
Eigen::MatrixXd SideBySide(const std::vector<Eigen::MatrixXd>& blocks, Eigen::Index rows,
                           Eigen::Index cols);

// "<output><-<input>" for every pair, output-major.
std::vector<std::string> PairNames(const std::vector<std::string>& outputs,
                                   const std::vector<std::string>& inputs);

void WriteArxGroup(const h5::Location& where, const std::string& name, const ArxModel& model,
                   const std::string& description);
// Reads and checks the shapes against q outputs and m inputs (InputError naming the group).
ArxModel ReadArxGroup(const h5::Location& where, const std::string& name, Eigen::Index q,
                      Eigen::Index m);

// pair_units: "<output unit>/<input unit>" per pair (empty: none written).
void WriteFirGroup(const h5::Location& where, const std::string& name, const FirModel& fir,
                   const std::vector<std::string>& pair_names,
                   const std::vector<std::string>& pair_units, const std::string& description);
FirModel ReadFirGroup(const h5::Location& where, const std::string& name, Eigen::Index q,
                      Eigen::Index m);

// A sequence of complex rows x cols matrices (one per frequency, say) as two float64 datasets
// <name>_real and <name>_imag, one row per matrix and its entries output-major (column
// i cols + j is entry (i, j)), with channel_names (the pair names, may be empty) and a
// description. Read checks the shapes (InputError naming the dataset).
void WriteComplexMatrices(const h5::Location& where, const std::string& name,
                          const std::vector<Eigen::MatrixXcd>& matrices,
                          const std::vector<std::string>& pair_names,
                          const std::string& description);
std::vector<Eigen::MatrixXcd> ReadComplexMatrices(const h5::Location& where,
                                                  const std::string& name, Eigen::Index rows,
                                                  Eigen::Index cols);

}  // namespace vibiso
