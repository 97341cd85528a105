// Atomic buffered output: O_EXCL temporary file in the target's directory, large write()
// calls, fsync-free close and rename(2) on commit; every failure becomes an IoError.
#include "writers/output_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <random>

#include "tetpress/errors.hpp"

namespace tetpress::detail {

OutputFile::OutputFile(std::filesystem::path target) : target_(std::move(target)) {
  buffer_.reserve(kFlushBytes + 4096);  // a block and the line that fills it: no regrowth
  std::random_device rd;
  for (int attempt = 0; attempt < 16; ++attempt) {
    const uint64_t r = (static_cast<uint64_t>(rd()) << 32) ^ rd();
    temp_ = target_.parent_path() / fmt::format(".{}.tmp{:016x}", target_.filename().string(), r);
    fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd_ >= 0) {
      return;
    }
    if (errno != EEXIST) {
      break;
    }
  }
  const int err = errno;
  temp_.clear();
  throw IoError(fmt::format("{}: cannot create the output file ({})", target_.string(), std::strerror(err)));
}

OutputFile::~OutputFile() {
  if (fd_ >= 0) {
    ::close(fd_);
  }
  if (!committed_ && !temp_.empty()) {
    std::error_code ec;
    std::filesystem::remove(temp_, ec);
  }
}

void OutputFile::fail(const std::string& what, int err) {
  throw IoError(fmt::format("{}: {} ({})", target_.string(), what, std::strerror(err)));
}

void OutputFile::flush() {
  const char* p = buffer_.data();
  std::size_t left = buffer_.size();
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      fail("cannot write", errno);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  buffer_.clear();
}

void OutputFile::bytes(const void* data, std::size_t size) {
  if (buffer_.size() + size > kFlushBytes) {
    flush();
  }
  if (size >= kFlushBytes) {
    const char* p = static_cast<const char*>(data);
    while (size > 0) {
      const ssize_t n = ::write(fd_, p, size);
      if (n < 0) {
        if (errno == EINTR) {
          continue;
        }
        fail("cannot write", errno);
      }
      p += n;
      size -= static_cast<std::size_t>(n);
    }
    return;
  }
  const char* p = static_cast<const char*>(data);
  buffer_.append(p, p + size);
}

void OutputFile::close() {
  if (fd_ < 0) {
    return;
  }
  flush();
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {
    fail("cannot write", errno);
  }
}

void OutputFile::commit() {
  close();
  if (std::rename(temp_.c_str(), target_.c_str()) != 0) {
    fail("cannot replace the output file", errno);
  }
  committed_ = true;
}

}  // namespace tetpress::detail
