/// CSV time histories (HistoryWriter) and the round-trip number format shared by the writers.

#include <stdio_ext.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>

#include "model/writers.h"

namespace memdem::model {

std::string format_double(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);  // shortest form that reads back bitwise equal
  return std::string(buf, r.ptr);
}

namespace {

std::runtime_error io_error(const std::string& what, const std::filesystem::path& file, int err) {
  return std::runtime_error("history writer: " + what + " " + file.string() + ": " + std::strerror(err));
}

}  // namespace

HistoryWriter::HistoryWriter(const std::filesystem::path& file, std::vector<std::string> columns)
    : path_(file), columns_(std::move(columns)) {
  if (columns_.empty()) throw std::invalid_argument("history writer: no columns for " + file.string());
  for (const std::string& c : columns_)
    if (c.empty() || c.find_first_of(",\"\r\n") != std::string::npos)
      throw std::invalid_argument("history writer: bad column name '" + c +
                                  "' (expected non-empty, without commas, quotes or line breaks)");
  if (path_.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(path_.parent_path(), ec);
    if (ec)
      throw std::runtime_error("history writer: cannot create the folder " +
                               path_.parent_path().string() + ": " + ec.message());
  }
  file_ = std::fopen(path_.c_str(), "w");
  if (!file_) throw io_error("cannot create", path_, errno);
  std::string header;
  for (std::size_t i = 0; i < columns_.size(); ++i) header += (i ? "," : "") + columns_[i];
  header += '\n';
  if (std::fwrite(header.data(), 1, header.size(), file_) != header.size() || std::fflush(file_) != 0) {
    const int err = errno;
    std::fclose(file_);
    file_ = nullptr;
    throw io_error("cannot write", path_, err);
  }
  committed_ = static_cast<long>(header.size());
  line_.reserve(columns_.size() * 25);
}

HistoryWriter::~HistoryWriter() {
  if (file_) std::fclose(file_);
}

HistoryWriter::HistoryWriter(HistoryWriter&& other) noexcept
    : path_(std::move(other.path_)),
      columns_(std::move(other.columns_)),
      file_(std::exchange(other.file_, nullptr)),
      line_(std::move(other.line_)),
      n_rows_(other.n_rows_),
      committed_(other.committed_) {}

HistoryWriter& HistoryWriter::operator=(HistoryWriter&& other) noexcept {
  if (this != &other) {
    if (file_) std::fclose(file_);
    path_ = std::move(other.path_);
    columns_ = std::move(other.columns_);
    file_ = std::exchange(other.file_, nullptr);
    line_ = std::move(other.line_);
    n_rows_ = other.n_rows_;
    committed_ = other.committed_;
  }
  return *this;
}

void HistoryWriter::write_row(const double* values, std::size_t n) {
  if (!file_) throw std::invalid_argument("history writer: " + path_.string() + " is closed");
  if (n != columns_.size())
    throw std::invalid_argument("history writer: row of " + std::to_string(n) + " values for " +
                                std::to_string(columns_.size()) + " columns in " + path_.string());
  line_.clear();
  char buf[32];
  for (std::size_t i = 0; i < n; ++i) {
    if (i) line_ += ',';
    const double x = values[i];
    if (std::isfinite(x)) {
      const auto r = std::to_chars(buf, buf + sizeof buf, x);
      line_.append(buf, r.ptr);
    } else {
      line_ += format_double(x);
    }
  }
  line_ += '\n';
  if (std::fwrite(line_.data(), 1, line_.size(), file_) != line_.size() || std::fflush(file_) != 0) {
    const int err = errno;
    // Drop what stdio still holds and cut the partial row off: the file ends with the last whole row.
    __fpurge(file_);
    std::clearerr(file_);
    if (::ftruncate(::fileno(file_), committed_) == 0) std::fseek(file_, committed_, SEEK_SET);
    throw io_error("cannot write", path_, err);
  }
  committed_ += static_cast<long>(line_.size());
  ++n_rows_;
}

void HistoryWriter::close() {
  if (!file_) return;
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (rc != 0) throw io_error("cannot close", path_, errno);
}

}  // namespace memdem::model
