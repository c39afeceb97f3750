// Private helpers for writing results as JSON (nlohmann::json); used by src/io and src/cli.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "tubecert/geometry/rational.h"

namespace tubecert::io {

/// The text of a result. Strings in it may hold a user's bytes that are not UTF-8 (a file
/// name): each such byte becomes U+FFFD instead of the JSON library throwing after the work.
inline std::string dump_json(const nlohmann::json& j, int indent = -1) {
  return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

/// A vector as a JSON array of numbers.
inline nlohmann::json to_json_vector(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

/// A matrix as a JSON array of rows.
inline nlohmann::json to_json_matrix(const Eigen::MatrixXd& m) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    a.push_back(row);
  }
  return a;
}

/// Sets obj[key] to the value, or to null with obj[key + "_reason"] explaining why. A present
/// value with a non-empty reason gets it as obj[key + "_note"] (a caveat, e.g. non-causal H1).
inline void put_maybe(nlohmann::json& obj, const std::string& key, const std::optional<double>& v,
                      const std::string& reason) {
  if (v) {
    obj[key] = *v;
    if (!reason.empty()) obj[key + "_note"] = reason;
  } else {
    obj[key] = nullptr;
    obj[key + "_reason"] = reason;
  }
}

}  // namespace tubecert::io
