#pragma once
// Pieces the HDF5 writer and reader share: an owning identifier, the one lock that serialises
// every call into the library, and a scope in which the library keeps its error stack to itself.
#include <hdf5.h>

#include <mutex>

namespace mesoshock::output {

// Owns one HDF5 identifier and closes it with the matching H5?close.
class Hid {
 public:
  using Closer = herr_t (*)(hid_t);
  Hid(hid_t id, Closer close) : id_(id), close_(close) {}
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  ~Hid() {
    if (id_ >= 0) close_(id_);
  }
  hid_t get() const { return id_; }

 private:
  hid_t id_;
  Closer close_;
};

// The library's global state (error stack, free lists) is not safe to drive from two threads
// unless it was built thread-safe (Debian's is not); the server writes from a worker pool while
// its service reads, so writer and reader take this one lock.
std::mutex& hdf5_mutex();

// Errors are reported by exception; while this lives, the library does not print its own stack.
class QuietHdf5Errors {
 public:
  QuietHdf5Errors() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  QuietHdf5Errors(const QuietHdf5Errors&) = delete;
  QuietHdf5Errors& operator=(const QuietHdf5Errors&) = delete;
  ~QuietHdf5Errors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

}  // namespace mesoshock::output
