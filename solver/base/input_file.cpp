#include "base/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "base/error.h"

namespace rad {

const char* fileKind(unsigned mode) {
  switch (mode & S_IFMT) {
    case S_IFREG: return "a regular file";
    case S_IFDIR: return "a directory";
    case S_IFIFO: return "a FIFO (named pipe)";
    case S_IFCHR: return "a character device";
    case S_IFBLK: return "a block device";
    case S_IFSOCK: return "a socket";
    default: return "a special file";
  }
}

std::string readInputFile(const std::string& path, const std::string& where, const std::string& shown,
                          uint64_t limit) {
  const std::string name = shown.empty() ? path : shown;
  auto fail = [&](const std::string& why) -> void {
    throw InputError(where.empty() ? name + ": cannot read file: " + why : where + "cannot read '" + name + "': " + why);
  };
  // O_NONBLOCK: opening a FIFO without a writer returns at once instead of waiting for one.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) fail(std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) fail(std::strerror(errno));
  if (!S_ISREG(st.st_mode))
    fail(std::string("it is ") + fileKind(st.st_mode) + ", not a regular file (inputs are read only from regular files)");
  const uint64_t size = uint64_t(st.st_size);
  if (size > limit)
    fail("it is " + std::to_string(size) + " bytes, more than the " + std::to_string(limit) +
         " bytes an input file may have");
  // A regular file never blocks; clear O_NONBLOCK anyway so a read is never short for that reason.
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  std::string text(size, '\0');
  size_t got = 0;
  while (got < size) {
    const ssize_t n = ::read(fd, text.data() + got, size - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) fail(std::strerror(errno));
    if (n == 0) break;  // shrank while being read: take what is there
    got += size_t(n);
  }
  text.resize(got);
  // Grew while being read: the size fstat gave is what was read (the memory bound holds).
  return text;
}

}  // namespace rad
