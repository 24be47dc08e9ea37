#pragma once
/// \file
/// The registration X_BS (robot base ← scan) as an optical tracker exports it: a 4×4 homogeneous matrix
/// in a text file.
///
/// File format (documented in docs/pose.md):
/// - 16 numbers, row-major (first row first), separated by whitespace and/or commas; brackets `[ ]`
///   and semicolons are ignored, so numpy's `np.savetxt`, MATLAB's `dlmwrite` and a pasted Python list
///   all read.
/// - `#` starts a comment to the end of the line. A comment of the form `# units: mm` or `# units: m`
///   (case-insensitive, anywhere in the file) sets the unit of the translation column; the default is
///   millimetres. Metres are converted to mm on reading.
/// - The matrix maps scan coordinates to robot-base coordinates: p_B = X_BS p_S.
/// Checks (each failure throws InputError naming the file and the problem): exactly 16 finite
/// numbers; bottom row 0 0 0 1 (to 1e-9); rotation block orthonormal (max |RᵀR − I| ≤ 1e-6);
/// det R = +1 (a reflection, det −1, is refused). Within those tolerances the rotation is
/// re-orthonormalised (nearest rotation, by SVD) so downstream code sees an exact rigid transform.

#include <Eigen/SVD>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"

namespace toothprep::pose {

struct RegistrationCheck {
  double orthonormal_tol = 1e-6;   ///< max |RᵀR − I| entry accepted
  double bottom_row_tol = 1e-9;    ///< max deviation of the bottom row from 0 0 0 1
};

/// Validates a 4×4 matrix as a rigid transform and returns it as an Isometry (rotation
/// re-orthonormalised). `source` names the input in the message. Throws InputError.
inline Isometry3<double> rigid_from_matrix(const Eigen::Matrix4d& M, const std::string& source,
                                           const RegistrationCheck& check = {}) {
  if (!M.allFinite()) throw InputError(source + ": the registration matrix contains NaN or infinite entries");
  const Eigen::RowVector4d bottom = M.row(3);
  if ((bottom - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > check.bottom_row_tol) {
    std::ostringstream os;
    os << source << ": the bottom row is " << bottom << ", expected 0 0 0 1 (not a rigid transform)";
    throw InputError(os.str());
  }
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  const double det = R.determinant();
  if (det < 0) {
    std::ostringstream os;
    os << source << ": the rotation has determinant " << det << " (a reflection, not a rigid transform)";
    throw InputError(os.str());
  }
  const double err = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(err <= check.orthonormal_tol)) {
    std::ostringstream os;
    os << source << ": the rotation is not orthonormal (max |R^T R - I| = " << std::setprecision(3) << err
       << " > " << check.orthonormal_tol << "; scaled or sheared, not a rigid transform)";
    throw InputError(os.str());
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Isometry3<double> X = Isometry3<double>::Identity();
  X.linear() = svd.matrixU() * svd.matrixV().transpose();
  X.translation() = M.topRightCorner<3, 1>();
  return X;
}

/// Parses the registration text (format above). `source` names it in messages.
inline Isometry3<double> parse_registration(std::string_view text, const std::string& source = "registration",
                                            const RegistrationCheck& check = {}) {
  std::vector<double> values;
  double scale = 1.0;   // to mm
  std::size_t line_no = 1;
  std::size_t i = 0;
  auto lower = [](std::string s) {
    for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  while (i < text.size()) {
    const char c = text[i];
    if (c == '\n') { ++line_no; ++i; continue; }
    if (c == '#') {
      const auto end = text.find('\n', i);
      const std::string comment = lower(std::string(text.substr(i + 1, end == std::string_view::npos ? text.npos : end - i - 1)));
      const auto u = comment.find("units:");
      if (u != std::string::npos) {
        std::string unit;
        std::istringstream(comment.substr(u + 6)) >> unit;
        if (unit == "mm" || unit == "millimetres" || unit == "millimeters") scale = 1.0;
        else if (unit == "m" || unit == "metres" || unit == "meters") scale = 1000.0;
        else throw InputError(source + ":" + std::to_string(line_no) + ": unknown units '" + unit + "' (mm or m)");
      }
      i = end == std::string_view::npos ? text.size() : end;
      continue;
    }
    if (std::isspace(static_cast<unsigned char>(c)) || c == ',' || c == ';' || c == '[' || c == ']') { ++i; continue; }
    std::size_t j = i;
    while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j])) && text[j] != ',' && text[j] != ';' &&
           text[j] != '[' && text[j] != ']' && text[j] != '#')
      ++j;
    const std::string_view tok = text.substr(i, j - i);
    double v = 0;
    const char* first = tok.data();
    if (!tok.empty() && tok.front() == '+') ++first;
    const auto [p, ec] = std::from_chars(first, tok.data() + tok.size(), v);
    if (ec != std::errc{} || p != tok.data() + tok.size()) {
      // from_chars does not parse "nan"/"inf" spellings uniformly; treat them as non-finite numbers.
      const std::string t = lower(std::string(tok));
      if (t == "nan" || t == "-nan" || t == "inf" || t == "-inf" || t == "+inf") {
        throw InputError(source + ":" + std::to_string(line_no) + ": the registration matrix contains '" +
                         std::string(tok) + "' (NaN or infinite entries)");
      }
      throw InputError(source + ":" + std::to_string(line_no) + ": '" + std::string(tok) + "' is not a number");
    }
    values.push_back(v);
    i = j;
  }
  if (values.size() != 16)
    throw InputError(source + ": expected 16 numbers (a 4x4 matrix, row-major), found " + std::to_string(values.size()));
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) M(r, k) = values[static_cast<std::size_t>(4 * r + k)];
  M.topRightCorner<3, 1>() *= scale;
  return rigid_from_matrix(M, source, check);
}

/// Reads a registration file (format above). Throws IoError if it cannot be opened, InputError if the
/// content is not a rigid 4×4 transform; messages name the file.
inline Isometry3<double> read_registration(const std::string& path, const RegistrationCheck& check = {}) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open registration file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_registration(ss.str(), path, check);
}

/// Writes X_BS in the same format (translation in mm, `# units: mm` header), full double precision.
inline void write_registration(const std::string& path, const Isometry3<double>& X_BS) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw IoError(path + ": cannot open for writing");
  out << "# toothprep registration X_BS (robot base <- scan), row-major 4x4\n# units: mm\n";
  out << std::setprecision(17);
  const Eigen::Matrix4d M = X_BS.matrix();
  for (int r = 0; r < 4; ++r) out << M(r, 0) << ' ' << M(r, 1) << ' ' << M(r, 2) << ' ' << M(r, 3) << '\n';
  if (!out) throw IoError(path + ": write failed");
}

}  // namespace toothprep::pose
