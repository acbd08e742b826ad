// Helpers shared by the numerics translation units (not part of the public API).
#ifndef OBSERVER_DESIGN_NUMERICS_INTERNAL_H
#define OBSERVER_DESIGN_NUMERICS_INTERNAL_H

#include "observer_design/numerics.h"

#include <Eigen/Dense>

#include <complex>
#include <sstream>
#include <string>
#include <vector>

namespace observer_design
{
namespace internal
{
using ComplexMatrix = Eigen::MatrixXcd;

inline bool isFinite(const Matrix& m)
{
  return m.allFinite();
}

/// Orthonormal basis (columns) of the orthogonal complement of range(m): N' m = 0. Absolute threshold on sigma.
Matrix leftNullSpace(const Matrix& m, double absolute_threshold);

/// Orthonormal basis (columns) of range(m), absolute threshold on sigma.
Matrix rangeBasis(const Matrix& m, double absolute_threshold);

/// Complex left null space: rows Y (d x rows(m)) with orthonormal rows and Y m = 0.
ComplexMatrix complexLeftNullRows(const ComplexMatrix& m, double absolute_threshold);

/// True if every row of c is a unit coordinate row e_j' (distinct j); fills the selected and the other columns.
bool isSelectionMatrix(const Matrix& c, std::vector<int>* selected, std::vector<int>* others);

/// Kronecker product.
Matrix kron(const Matrix& a, const Matrix& b);

/// Clusters nearly equal eigenvalues (distance <= tolerance, transitively) and returns each cluster's mean
/// with its size; conjugate symmetry is restored (clusters with |Im| <= tolerance become real).
struct EigenCluster
{
  std::complex<double> value;
  int multiplicity = 0;
};
std::vector<EigenCluster> clusterEigenvalues(const ComplexVector& values, double tolerance);

/// Formats a complex number compactly, e.g. "-4.000" or "-1.500+1.500i".
std::string formatComplex(std::complex<double> value, int precision = 4);

/// Formats a list of complex numbers "{a, b, ...}".
std::string formatComplexList(const std::vector<std::complex<double>>& values, int precision = 4);

}  // namespace internal
}  // namespace observer_design

#endif  // OBSERVER_DESIGN_NUMERICS_INTERNAL_H
