// Internal: strict, non-throwing reading of YAML nodes with key-path error messages (Ceres IsValid style).
#ifndef OBSERVER_DESIGN_YAML_READER_H
#define OBSERVER_DESIGN_YAML_READER_H

#include <observer_design/numerics.h>

#include <yaml-cpp/yaml.h>

#include <complex>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace observer_design
{
namespace internal
{
/// Short printable form of a node for error messages.
std::string describeNode(const YAML::Node& node);

/// True for the YAML spellings of NaN and infinity (.nan, .inf, -.Inf, ...).
bool isNonFiniteScalar(const std::string& scalar);

/// " (see DOC)" for a message that points the reader to the document `doc` of the format; "" for no document.
std::string seeDocument(const std::string& doc);

class YamlReader
{
public:
  /// Every message it adds ends with " (see `document`)" unless `document` is empty.
  explicit YamlReader(std::vector<std::string>* errors, std::string document = "")
    : errors_(errors), document_(std::move(document))
  {}

  /// "path: value is invalid: rule".
  void fail(const std::string& path, const YAML::Node& value, const std::string& rule);
  /// "path: rule" (for messages with no single offending value).
  void failPlain(const std::string& path, const std::string& message);
  void missing(const std::string& path, const std::string& what);
  /// A complete message produced elsewhere (already pointing to its document), added unchanged.
  void addRaw(const std::string& message) { errors_->push_back(message); }

  /// The node must be a map whose keys are all in `allowed` (each once).
  bool checkMap(const YAML::Node& node, const std::string& path, const std::vector<std::string>& allowed);
  bool readString(const YAML::Node& node, const std::string& path, std::string* out);
  bool readNumber(const YAML::Node& node, const std::string& path, double* out);
  bool readInteger(const YAML::Node& node, const std::string& path, int* out);
  /// Number that must satisfy `rule_ok`; `rule` describes it for the message ("must be > 0 (...)").
  bool readNumberWith(const YAML::Node& node, const std::string& path, double* out,
                      const std::function<bool(double)>& rule_ok, const std::string& rule);
  /// Matrix as a list of rows; rows/cols < 0 mean "any". `[]` is accepted when either expected size is 0.
  bool readMatrix(const YAML::Node& node, const std::string& path, int rows, int cols, Matrix* out);
  /// One complex value: a number or [re, im].
  bool readComplex(const YAML::Node& node, const std::string& path, std::complex<double>* out);
  /// List of complex values; `count` < 0 means any length.
  bool readComplexList(const YAML::Node& node, const std::string& path, int count,
                       std::vector<std::complex<double>>* out);
  /// Every scalar below `node` must not be a YAML NaN/Inf spelling.
  bool checkAllFinite(const YAML::Node& node, const std::string& path);

  size_t errorCount() const { return errors_->size(); }

private:
  void add(const std::string& message) { errors_->push_back(message + seeDocument(document_)); }

  std::vector<std::string>* errors_;
  std::string document_;
};

std::string joinPath(const std::string& parent, const std::string& key);
std::string indexPath(const std::string& parent, size_t index);

}  // namespace internal
}  // namespace observer_design

#endif  // OBSERVER_DESIGN_YAML_READER_H
