#include "armguard/cli/reference_csv.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string_view>
#include <system_error>

#include "armguard/cli/run_bounds.h"
#include "armguard/cli/scenario_parser.h"

namespace armguard::cli {

namespace {

constexpr const char* kAccepted =
    "a CSV file with the header t,q1,q2 or t,q1,q2,v1,v2, then at least two rows of finite "
    "numbers (s, rad, rad/s), t strictly increasing from t >= 0";

// One line of the file without its line end ("\n" or "\r\n").
std::string_view NextLine(std::string_view text, std::size_t* at) {
  const std::size_t start = *at;
  std::size_t end = text.find('\n', start);
  if (end == std::string_view::npos) end = text.size();
  *at = end + 1;
  std::string_view line = text.substr(start, end - start);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

}  // namespace

void ReadReferenceCsv(const std::string& path, const std::string& key, ReferenceSpec* reference) {
  const auto fail_file = [&](const std::string& problem) {
    throw ScenarioError(path, 0, 0, key, "'" + path + "'", problem, kAccepted);
  };
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) fail_file("is not a readable file");
  // Room for the rows allowed, each of five numbers of up to 25 characters.
  const auto size = std::filesystem::file_size(path, error);
  if (error || size > kMostCsvRows * 5 * 26) {
    fail_file("is larger than " + std::to_string(kMostCsvRows) + " rows can be");
  }
  std::ifstream in(path, std::ios::binary);
  std::string text(static_cast<std::size_t>(size), '\0');
  if (!in.read(text.data(), static_cast<std::streamsize>(size))) fail_file("cannot be read");

  std::size_t at = 0;
  int line_number = 1;
  const std::string_view header = NextLine(text, &at);
  const bool velocities = header == "t,q1,q2,v1,v2";
  if (!velocities && header != "t,q1,q2") {
    throw ScenarioError(path, 1, 1, "(header)", "'" + std::string(header) + "'",
                        "is not a reference's header", "t,q1,q2 or t,q1,q2,v1,v2");
  }
  const char* const names[] = {"t", "q1", "q2", "v1", "v2"};
  const std::size_t columns = velocities ? 5 : 3;
  reference->knots.clear();
  reference->velocities.clear();
  // Exactly the rows' room: a vector grown by doubling holds up to twice it.
  const auto lines = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
  const std::size_t rows = std::min(kMostCsvRows, lines + 1);
  reference->knots.reserve(rows);
  if (velocities) reference->velocities.reserve(rows);
  while (at < text.size()) {
    ++line_number;
    const std::string_view line = NextLine(text, &at);
    if (line.empty() && at >= text.size()) break;  // the last line's end
    if (reference->knots.size() == kMostCsvRows) {
      throw ScenarioError(path, line_number, 1, "(rows)", std::to_string(line_number - 1) + " rows",
                          "has more rows than a reference may",
                          "at most " + std::to_string(kMostCsvRows) + " rows");
    }
    double values[5] = {};
    std::size_t column = 0, position = 0;
    for (; column < columns; ++column) {
      if (position > line.size()) {
        throw ScenarioError(path, line_number, static_cast<int>(line.size()) + 1, names[column],
                            "(nothing)", "is missing", std::string(header) + " in each row");
      }
      const std::size_t end = std::min(line.find(',', position), line.size());
      const std::string_view field = line.substr(position, end - position);
      const auto fail_field = [&](const std::string& problem, const std::string& accepted) {
        throw ScenarioError(path, line_number, static_cast<int>(position) + 1, names[column],
                            "'" + std::string(field) + "'", problem, accepted);
      };
      const auto result =
          std::from_chars(field.data(), field.data() + field.size(), values[column]);
      if (result.ec != std::errc() || result.ptr != field.data() + field.size() ||
          !std::isfinite(values[column])) {
        fail_field("is not a finite number", "a finite number");
      }
      position = end + 1;
    }
    if (position <= line.size()) {
      throw ScenarioError(path, line_number, static_cast<int>(position) + 1, "(row)",
                          "'" + std::string(line) + "'", "has more fields than the header",
                          std::to_string(columns) + " fields: " + std::string(header));
    }
    const double t = values[0];
    if (reference->knots.empty() ? !(t >= 0.0) : !(t > reference->knots.back().t)) {
      throw ScenarioError(
          path, line_number, 1, "t", FormatNumber(t),
          reference->knots.empty() ? "starts before t = 0" : "does not come after the row before",
          reference->knots.empty()
              ? std::string("t >= 0 (s)")
              : "t strictly increasing (after " + FormatNumber(reference->knots.back().t) + " s)");
    }
    reference->knots.push_back(Knot{t, {values[1], values[2]}});
    if (velocities) reference->velocities.push_back({values[3], values[4]});
  }
  if (reference->knots.size() < 2) {
    throw ScenarioError(path, line_number, 1, "(rows)",
                        std::to_string(reference->knots.size()) + " rows",
                        "has fewer than two rows", kAccepted);
  }
}

}  // namespace armguard::cli
