#include "core/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace camsim {

namespace {

std::string mib(uint64_t bytes) { return std::to_string(bytes >> 20) + " MiB"; }

// Opens without blocking (a FIFO would wait for a writer) and checks the descriptor's file.
int openChecked(const std::string& path, uint64_t maxBytes, const std::string& what, uint64_t& size) {
  if (path.empty()) throw InputFileError(what + ": the file name is empty");
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) throw InputFileError("cannot open " + what + " '" + path + "': " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    throw InputFileError("cannot open " + what + " '" + path + "': " + std::strerror(e));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    const char* kind = S_ISDIR(st.st_mode)    ? "a folder"
                       : S_ISFIFO(st.st_mode) ? "a FIFO"
                       : S_ISCHR(st.st_mode)  ? "a character device"
                       : S_ISBLK(st.st_mode)  ? "a block device"
                       : S_ISSOCK(st.st_mode) ? "a socket"
                                              : "not a regular file";
    throw InputFileError(what + " '" + path + "' is " + kind + ", not a regular file");
  }
  size = static_cast<uint64_t>(st.st_size);
  if (size > maxBytes) {
    ::close(fd);
    throw InputFileError(what + " '" + path + "' is " + mib(size) + ", more than the " + mib(maxBytes) +
                         " camsim reads for one");
  }
  return fd;
}

}  // namespace

uint64_t checkInputFile(const std::string& path, uint64_t maxBytes, const std::string& what) {
  uint64_t size = 0;
  ::close(openChecked(path, maxBytes, what, size));
  return size;
}

std::string readInputFile(const std::string& path, uint64_t maxBytes, const std::string& what) {
  uint64_t size = 0;
  const int fd = openChecked(path, maxBytes, what, size);
  std::string out;
  out.resize(size);
  size_t got = 0;
  // The file may grow after fstat: read at most its checked size, and note if more follows.
  while (got < size) {
    const ssize_t n = ::read(fd, out.data() + got, size - got);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      throw InputFileError("cannot read " + what + " '" + path + "': " + std::strerror(e));
    }
    if (n == 0) break;
    got += static_cast<size_t>(n);
  }
  ::close(fd);
  out.resize(got);
  return out;
}

}  // namespace camsim
