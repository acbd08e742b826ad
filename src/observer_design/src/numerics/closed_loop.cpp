// Plant plus every robot's observer (docs/observer_design.md, closed-loop verification). With u_i = K_i z_i + W_i C_i
// x,
//   x'   = (A + sum_i B_i W_i C_i) x + sum_i B_i K_i z_i
//   z_i' = E_i z_i + L_i B_i u_i + G_i C_i x = (L_i B_i W_i C_i + G_i C_i) x + (E_i + L_i B_i K_i) z_i
// (robot i's observer sees its own input only, so there are no z_i-z_j couplings).
#include "numerics_internal.h"

#include <limits>

namespace observer_design
{
ClosedLoop closedLoop(const Matrix& a, const std::vector<Matrix>& b, const std::vector<Matrix>& c,
                      const std::vector<FunctionalObserver>& observers)
{
  ClosedLoop out;
  out.spectral_abscissa = std::numeric_limits<double>::infinity();
  const Eigen::Index n = a.rows();
  if (n == 0 || a.cols() != n || b.size() != c.size() || b.size() != observers.size() || b.empty())
  {
    out.message = "closed loop: need a non-empty square A and one B_i, C_i and observer per robot";
    return out;
  }
  if (!a.allFinite())
  {
    out.message = "closed loop: A contains NaN or Inf";
    return out;
  }
  Eigen::Index total = n;
  for (size_t i = 0; i < b.size(); ++i)
  {
    const FunctionalObserver& o = observers[i];
    const Eigen::Index m_i = b[i].cols(), r_i = c[i].rows(), p = o.order;
    const bool sizes_ok = b[i].rows() == n && c[i].cols() == n && p >= 0 && o.E.rows() == p && o.E.cols() == p &&
                          o.L.rows() == p && o.L.cols() == n && o.G.rows() == p && o.G.cols() == r_i &&
                          o.K.rows() == m_i && o.K.cols() == p && o.W.rows() == m_i && o.W.cols() == r_i;
    if (!sizes_ok)
    {
      out.message =
          "closed loop: robot " + std::to_string(i) + "'s B_i, C_i or observer matrices have inconsistent sizes";
      return out;
    }
    if (!b[i].allFinite() || !c[i].allFinite() || !o.E.allFinite() || !o.L.allFinite() || !o.G.allFinite() ||
        !o.K.allFinite() || !o.W.allFinite())
    {
      out.message = "closed loop: robot " + std::to_string(i) + " has NaN or Inf entries";
      return out;
    }
    total += p;
  }
  out.M = Matrix::Zero(total, total);
  out.M.topLeftCorner(n, n) = a;
  Eigen::Index offset = n;
  for (size_t i = 0; i < b.size(); ++i)
  {
    const FunctionalObserver& o = observers[i];
    const Eigen::Index p = o.order;
    out.M.topLeftCorner(n, n) += b[i] * (o.W * c[i]);  // this order: O(n m_i r_i), not O(n^2 r_i)
    if (p > 0)
    {
      out.M.block(0, offset, n, p) = b[i] * o.K;
      const Matrix lb = o.L * b[i];  // p x m_i
      out.M.block(offset, 0, p, n) = (lb * o.W + o.G) * c[i];
      out.M.block(offset, offset, p, p) = o.E + lb * o.K;
    }
    offset += p;
  }
  out.eigenvalues = sortedEigenvalues(out.M);
  if (out.eigenvalues.size() != total)
  {
    out.message = "closed loop: the eigenvalue computation failed";
    return out;
  }
  out.spectral_abscissa = out.eigenvalues.real().maxCoeff();
  out.ok = true;
  return out;
}

}  // namespace observer_design
