#include "opencv_storage.hpp"

#include "stereonav/io/text_file.hpp"

#include <algorithm>
#include <cmath>
#include <regex>

#include <opencv2/core/persistence.hpp>

namespace stereonav::io::detail {
namespace {

constexpr int kMaxDepth = 64;  // an OpenCV storage file nests a matrix in a map: depth 3

/// XML as OpenCV writes it, checked before its parser sees it (both found by fuzz_calibration):
/// ASCII text, since a NUL byte in the header made OpenCV 4.6's XML parser dereference a null
/// pointer; and the declaration and root element as OpenCV writes them, since a malformed
/// declaration (`<?xml \tLn-=`) did the same.
void checkXmlText(const std::string& text, const std::string& file, const char* what) {
  const auto bad = std::find_if(text.begin(), text.end(), [](char ch) {
    const auto c = static_cast<unsigned char>(ch);
    return (c < 0x20 && c != '\n' && c != '\t') || c >= 0x7f;
  });
  if (bad != text.end()) {
    throw Error(fmt::format("cannot parse {} '{}': byte {} is 0x{:02x}, not printable ASCII; an OpenCV XML file as "
                            "OpenCV writes it is ASCII text",
                            what, file, bad - text.begin(), static_cast<unsigned char>(*bad)));
  }
  static const std::regex kXmlHead(R"(\s*<\?xml version="1\.0"( encoding="[A-Za-z0-9_-]+")?\?>\s*<opencv_storage>)");
  if (!std::regex_search(text.substr(0, 200), kXmlHead, std::regex_constants::match_continuous)) {
    throw Error(fmt::format(
        "cannot parse {} '{}': an XML file must begin <?xml version=\"1.0\"?> <opencv_storage>, as OpenCV writes it",
        what, file));
  }
}

/// Copies an OpenCV node (map, sequence, int, real, string) into a yaml-cpp node.
YAML::Node toYaml(const cv::FileNode& node, int depth, const std::string& file, const char* what) {
  if (depth > kMaxDepth) throw Error(fmt::format("cannot parse {} '{}': nested deeper than {}", what, file, kMaxDepth));
  if (node.isMap()) {
    YAML::Node map(YAML::NodeType::Map);
    for (const cv::FileNode& child : node) map[child.name()] = toYaml(child, depth + 1, file, what);
    return map;
  }
  if (node.isSeq()) {
    YAML::Node seq(YAML::NodeType::Sequence);
    for (const cv::FileNode& child : node) seq.push_back(toYaml(child, depth + 1, file, what));
    return seq;
  }
  if (node.isInt()) return YAML::Node(fmt::format("{}", static_cast<int>(node)));
  if (node.isReal()) return YAML::Node(fmt::format("{:.17g}", static_cast<double>(node)));
  if (node.isString()) return YAML::Node(node.string());
  return YAML::Node(YAML::NodeType::Null);
}

YAML::Node loadXml(const std::string& text, const std::string& file, const char* what) {
  checkXmlText(text, file, what);
  cv::FileStorage fs;
  try {
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);  // the checked text, not the file again
  } catch (const std::exception&) {
    fs.release();
  }
  if (!fs.isOpened()) throw Error(fmt::format("cannot parse {} '{}': not an OpenCV XML file", what, file));
  return toYaml(fs.root(), 0, file, what);
}

YAML::Node loadYaml(std::string text) {
  // OpenCV writes its own directive, `%YAML:1.0`, which is not YAML's `%YAML 1.0`: it becomes a
  // comment, so that line numbers stay those of the file.
  static const std::regex kOpenCvDirective(R"(^\s*%YAML:[0-9]+\.[0-9]+)");
  std::smatch directive;
  if (std::regex_search(text, directive, kOpenCvDirective)) {
    text[static_cast<std::size_t>(directive.position(0)) + directive.str(0).find('%')] = '#';
  }
  return YAML::Load(text);
}

}  // namespace

YAML::Node loadOpenCvStorage(const std::filesystem::path& path, const char* what) {
  const std::string file = path.string();
  std::string text = readTextFileBounded(path, 1u << 20, fmt::format("cannot read {}", what));  // these files are a few kB
  // Line ends as newlines (CR LF one, a lone CR another): OpenCV 4.6's parsers looped for ever on runs
  // of carriage returns (found by fuzz_calibration).
  std::string lines;
  lines.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '\r')
      lines += text[i];
    else if (i + 1 >= text.size() || text[i + 1] != '\n')
      lines += '\n';
  }
  const std::size_t first = lines.find_first_not_of(" \t\n");
  YAML::Node root = first != std::string::npos && lines[first] == '<' ? loadXml(lines, file, what) : loadYaml(lines);
  if (!root.IsMap()) {
    throw Error(fmt::format("cannot parse {} '{}': its top level is not a map of fields (see docs/formats.md)", what,
                            file));
  }
  return root;
}

double storageNumber(const YAML::Node& node, const std::string& where) {
  double v = NAN;
  if (!node.IsScalar() || !YAML::convert<double>::decode(node, v)) {
    throw Error(fmt::format("{} is not a number", where));
  }
  if (!std::isfinite(v)) throw Error(fmt::format("{} holds NaN or inf", where));
  return v;
}

Eigen::MatrixXd storageMatrix(const YAML::Node& node, const std::string& where) {
  constexpr int kMaxSide = 16;  // a calibration's matrices are at most 4x4, its distortions 14 long
  const auto side = [&](const char* key) {
    const YAML::Node n = node.IsMap() ? node[key] : YAML::Node();
    double v = 0;
    if (!n || !n.IsScalar() || !YAML::convert<double>::decode(n, v) || !(v >= 1 && v <= kMaxSide) ||
        v != std::floor(v)) {
      throw Error(fmt::format("{} is not a matrix of at most {}x{} (rows, cols, dt, data)", where, kMaxSide, kMaxSide));
    }
    return static_cast<int>(v);
  };
  const int rows = side("rows"), cols = side("cols");
  const YAML::Node dt = node["dt"], data = node["data"];
  // One channel of one of OpenCV's depths (u c w s i f d); "3d" would be three channels.
  static const std::regex kOneChannel("1?[ucwsifd]");
  if (!dt || !dt.IsScalar() || !std::regex_match(dt.Scalar(), kOneChannel)) {
    throw Error(fmt::format("{} is not a one-channel matrix: its dt must be one of u c w s i f d", where));
  }
  if (!data || !data.IsSequence() || data.size() != static_cast<std::size_t>(rows * cols)) {
    throw Error(fmt::format("{} is not a matrix: its data must hold rows x cols = {} numbers", where, rows * cols));
  }
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < rows * cols; ++i) {
    m(i / cols, i % cols) = storageNumber(data[static_cast<std::size_t>(i)], where);
  }
  return m;
}

}  // namespace stereonav::io::detail
