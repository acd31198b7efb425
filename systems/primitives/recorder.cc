#include "armguard/systems/primitives/recorder.h"

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace armguard::systems {

namespace {

/// Shortest text that reads back as the same double (std::to_chars: a
/// fifth of the time of printf's %.17g, and 0.4 reads 0.4, not
/// 0.40000000000000002).
void AppendNumber(std::string* row, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  row->append(buffer, result.ptr);
}

}  // namespace

Recorder::Recorder(int size, RecorderSettings settings) : settings_(std::move(settings)) {
  if (!(std::isfinite(settings_.period) && settings_.period >= 0.0)) {
    std::ostringstream message;
    message << "Recorder: period " << settings_.period
            << " must be finite and >= 0 (0 = every step)";
    throw std::invalid_argument(message.str());
  }
  if (!(std::isfinite(settings_.flush_interval) && settings_.flush_interval >= 0.0)) {
    std::ostringstream message;
    message << "Recorder: flush_interval " << settings_.flush_interval
            << " must be finite and >= 0 (0 = after every row)";
    throw std::invalid_argument(message.str());
  }
  columns_ = settings_.column_names;
  if (columns_.empty()) {
    for (int i = 0; i < size; ++i) columns_.push_back("u" + std::to_string(i));
  }
  if (!settings_.value_names.empty() && static_cast<int>(settings_.value_names.size()) != size) {
    throw std::invalid_argument("Recorder: value_names has " +
                                std::to_string(settings_.value_names.size()) +
                                " entries for an input of size " + std::to_string(size) +
                                "; give one (possibly empty) list per column");
  }
  if (static_cast<int>(columns_.size()) != size) {
    throw std::invalid_argument("Recorder: " + std::to_string(columns_.size()) +
                                " column names for an input of size " + std::to_string(size));
  }
  DeclareVectorInputPort("input", size);
  VectorLog model;
  model.width = size;
  log_index_ = DeclareRecord(std::move(model));
  // Room is reserved in each Context's own log (a copied vector does not keep
  // its capacity), once, before the run starts.
  DeclareInitializationEvent([this, size](Context* context) {
    VectorLog& log = context->get_mutable_record<VectorLog>(log_index_);
    log.times.reserve(settings_.reserve);
    log.data.reserve(static_cast<std::size_t>(settings_.reserve) * size);
    log.row.reserve(32 * static_cast<std::size_t>(size + 1));
  });
  if (settings_.period > 0.0) {
    DeclarePeriodicPublishEvent(settings_.period, 0.0, [this](const Context& c) { Log(c); });
  } else {
    DeclarePerStepPublishEvent([this](const Context& c) { Log(c); });
  }
}

const VectorLog& Recorder::GetLog(const Context& context) const {
  ValidateContext(context);
  return context.get_record<VectorLog>(log_index_);
}

std::string Recorder::HeaderRow() const {
  std::string header = "t";
  for (const std::string& name : columns_) header += "," + name;
  return header + "\n";
}

void Recorder::Log(const Context& context) const {
  VectorLog& log = context.get_mutable_record<VectorLog>(log_index_);
  const Eigen::VectorXd& u = EvalInput(context, 0);
  if (settings_.keep_in_memory) {
    log.times.push_back(context.get_time());
    log.data.insert(log.data.end(), u.data(), u.data() + u.size());
  }
  if (settings_.csv_path.empty()) return;
  if (!log.csv) {
    log.csv = std::make_shared<std::ofstream>(settings_.csv_path);
    if (!*log.csv) throw std::runtime_error("Recorder: cannot write '" + settings_.csv_path + "'");
    *log.csv << HeaderRow();
  }
  std::string& row = log.row;
  row.clear();
  AppendRow(&row, context.get_time(), u.data());
  log.csv->write(row.data(), static_cast<std::streamsize>(row.size()));
  const auto now = std::chrono::steady_clock::now();
  if (now - log.flushed >= std::chrono::duration<double>(settings_.flush_interval)) {
    log.csv->flush();
    log.flushed = now;
  }
}

void Recorder::AppendRow(std::string* row, double time, const double* values) const {
  AppendNumber(row, time);
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    row->push_back(',');
    const double value = values[i];
    if (i < settings_.value_names.size() && !settings_.value_names[i].empty()) {
      const auto& names = settings_.value_names[i];
      if (value >= 0.0 && value < static_cast<double>(names.size()) && value == std::floor(value)) {
        row->append(names[static_cast<std::size_t>(value)]);
        continue;
      }
    }
    AppendNumber(row, value);
  }
  row->push_back('\n');
}

void Recorder::WriteCsv(const Context& context, const std::string& path) const {
  const VectorLog& log = GetLog(context);
  std::ofstream out(path);
  if (!out) throw std::runtime_error("Recorder: cannot write '" + path + "'");
  out << HeaderRow();
  std::string row;
  for (int k = 0; k < log.num_samples(); ++k) {
    row.clear();
    AppendRow(&row, log.times[k], log.data.data() + static_cast<std::size_t>(k) * log.width);
    out << row;
  }
  if (!out) throw std::runtime_error("Recorder: writing '" + path + "' failed");
}

}  // namespace armguard::systems
