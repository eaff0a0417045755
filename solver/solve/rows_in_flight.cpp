#include "solve/rows_in_flight.h"

#include <algorithm>

#include "base/clock.h"

namespace rad {

RowsInFlight::RowsInFlight(FormFactorSource& source, std::vector<ShooterRequest> requests, size_t slice)
    : source_(source), requests_(std::move(requests)), rows_(requests_.size()), rowsComputed_(source.rowsComputed()) {
  worker_ = std::thread([this, slice] { run(std::max<size_t>(1, slice)); });
}

RowsInFlight::~RowsInFlight() {
  cancel_ = true;  // an unwinding solve does not wait for the slices not begun
  if (worker_.joinable()) worker_.join();
}

void RowsInFlight::run(size_t slice) {
  for (size_t first = 0; first < requests_.size() && !cancel_;) {
    const size_t n = first == 0 ? 1 : std::min(slice, requests_.size() - first);
    const double t0 = now();
    try {
      source_.computeRows(std::span<const ShooterRequest>(requests_).subspan(first, n),
                          std::span<SparseRow>(rows_).subspan(first, n));
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = std::current_exception();
      finished_ = true;
      cv_.notify_all();
      return;
    }
    const uint64_t made = source_.rowsComputed();
    first += n;
    std::lock_guard<std::mutex> lock(mutex_);
    workSeconds_ += now() - t0;
    rowsComputed_ = made;
    done_ = first;
    cv_.notify_all();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  finished_ = true;
  cv_.notify_all();
}

void RowsInFlight::wait(size_t i) {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [&] { return done_ > i || finished_; });
  if (done_ > i) return;
  if (error_) std::rethrow_exception(error_);
}

uint64_t RowsInFlight::rowsComputed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return rowsComputed_;
}

double RowsInFlight::workSeconds() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return workSeconds_;
}

}  // namespace rad
