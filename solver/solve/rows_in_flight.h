// A batch of rows made on a worker thread while the solver shoots: the source's computeRows
// runs on slices of the request in order (the shooter's own row alone first, so its shot can
// start at once), and wait(i) blocks until row i's slice is done. The requests (patches and
// seeds) are fixed when the batch starts and every row depends only on its own request, so
// each row is the one a single computeRows call over the whole batch would have made.
//
// While a batch is in flight the worker owns the source: nothing else may call it (nor submit
// to its device) until wait(all) returns. The destructor waits for the worker; an exception
// the source threw is rethrown by the wait that reaches its slice.
#pragma once
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "formfactor/form_factors.h"

namespace rad {

class RowsInFlight {
 public:
  // Slices: [0, 1), then pieces of at most `slice` rows.
  RowsInFlight(FormFactorSource& source, std::vector<ShooterRequest> requests, size_t slice);
  ~RowsInFlight();
  RowsInFlight(const RowsInFlight&) = delete;
  RowsInFlight& operator=(const RowsInFlight&) = delete;

  const std::vector<ShooterRequest>& requests() const { return requests_; }
  // Blocks until rows [0, i] are made; then row(j) for j <= i is final.
  void wait(size_t i);
  void waitAll() { if (!requests_.empty()) wait(requests_.size() - 1); }
  SparseRow& row(size_t i) { return rows_[i]; }
  // The source's rowsComputed() after the last finished slice.
  uint64_t rowsComputed() const;
  // Seconds the worker spent in computeRows (its wall time), so far.
  double workSeconds() const;

 private:
  void run(size_t slice);

  FormFactorSource& source_;
  std::vector<ShooterRequest> requests_;
  std::vector<SparseRow> rows_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  size_t done_ = 0;           // rows [0, done_) are made
  bool finished_ = false;     // the worker returned (all made, or failed)
  std::exception_ptr error_;  // what the source threw
  std::atomic<bool> cancel_{false};
  uint64_t rowsComputed_ = 0;
  double workSeconds_ = 0.0;
  std::thread worker_;
};

}  // namespace rad
