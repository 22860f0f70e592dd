#include "opencv_storage.hpp"

#include "stereonav/io/text_file.hpp"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <regex>

namespace stereonav::io::detail {

cv::FileStorage openTextStorage(const std::filesystem::path& path, const char* what) {
  const std::string file = path.string();
  std::string text = readTextFileBounded(path, 1u << 20, fmt::format("cannot read {}", what));  // these files are a few kB
  // Line ends as newlines: OpenCV 4.6's YAML parser never returns from a run of carriage returns
  // inside a flow sequence (found by fuzz_calibration). A CR LF is one newline, a lone CR another.
  std::string lines;
  lines.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '\r')
      lines += text[i];
    else if (i + 1 >= text.size() || text[i + 1] != '\n')
      lines += '\n';
  }
  text = std::move(lines);
  const auto bad = std::find_if(text.begin(), text.end(), [](char ch) {
    const auto c = static_cast<unsigned char>(ch);
    return (c < 0x20 && c != '\n' && c != '\t') || c >= 0x7f;
  });
  if (bad != text.end()) {
    throw Error(
        fmt::format("cannot parse {} '{}': byte {} is 0x{:02x}, not printable ASCII; an OpenCV YAML/XML "
                    "file as OpenCV writes it is ASCII text",
                    what, file, bad - text.begin(), static_cast<unsigned char>(*bad)));
  }
  // One YAML document: a second %YAML directive made OpenCV 4.6's YAML parser loop for ever (found by
  // fuzz_frame).
  if (const std::size_t directive = text.find("%YAML");
      directive != std::string::npos && text.find("%YAML", directive + 1) != std::string::npos) {
    throw Error(fmt::format("cannot parse {} '{}': more than one %YAML directive: one document a file", what, file));
  }
  // An XML file must open as OpenCV writes it: OpenCV 4.6's XML parser dereferences a null pointer
  // on a malformed declaration (found by fuzz_calibration: `<?xml \tLn-=`).
  const std::size_t first = text.find_first_not_of(" \t\n");
  if (first != std::string::npos && text[first] == '<') {
    static const std::regex kXmlHead(R"(<\?xml version="1\.0"( encoding="[A-Za-z0-9_-]+")?\?>\s*<opencv_storage>)");
    std::smatch head;
    const std::string start = text.substr(first, 200);
    if (!std::regex_search(start, head, kXmlHead, std::regex_constants::match_continuous)) {
      throw Error(
          fmt::format("cannot parse {} '{}': an XML file must begin <?xml version=\"1.0\"?> <opencv_storage>, "
                      "as OpenCV writes it",
                      what, file));
    }
  }
  cv::FileStorage fs;
  try {
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);  // the checked text, not the file again
  } catch (const std::exception&) {
    fs.release();
  }
  if (!fs.isOpened()) throw Error(fmt::format("cannot parse {} '{}': not an OpenCV YAML/XML file", what, file));
  return fs;
}

}  // namespace stereonav::io::detail
