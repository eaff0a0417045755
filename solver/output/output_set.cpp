#include "output/output_set.h"

#include <fcntl.h>
#include <linux/magic.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/vfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>
#include <system_error>

#include "base/error.h"

namespace fs = std::filesystem;

namespace rad {

namespace {

std::string errnoText(int err) { return std::strerror(err); }

void syncDirectory(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);  // best effort: the renames are already atomic; this makes them durable
  ::close(fd);
}

const char* virtualFilesystem(long type) {
  switch (type) {
    case PROC_SUPER_MAGIC: return "proc";
    case SYSFS_MAGIC: return "sysfs";
    case CGROUP_SUPER_MAGIC: return "cgroup";
    case CGROUP2_SUPER_MAGIC: return "cgroup2";
    case DEVPTS_SUPER_MAGIC: return "devpts";
    case DEBUGFS_MAGIC: return "debugfs";
    default: return nullptr;
  }
}

}  // namespace

long lockOwner(const std::string& lockPath) {
  std::FILE* f = std::fopen(lockPath.c_str(), "r");
  if (!f) return 0;
  long pid = 0;
  if (std::fscanf(f, "%ld", &pid) != 1) pid = 0;
  std::fclose(f);
  return pid;
}

OutputSet::OutputSet(std::string dirArg) : dir_(dirArg.empty() ? std::string(".") : std::move(dirArg)) {
  auto fail = [&](const std::string& reason) {
    throw InputError("--out: " + dir_ + ": cannot write output directory: " + reason);
  };
  std::error_code ec;
  fs::path abs = fs::absolute(dir_, ec).lexically_normal();
  if (ec) fail(ec.message());
  if (abs.filename().empty()) abs = abs.parent_path();  // "out/" -> "out"
  struct stat link {};
  if (::lstat(abs.c_str(), &link) == 0 && S_ISLNK(link.st_mode)) {
    abs = fs::canonical(abs, ec);  // swap the directory the link names, keep the link
    if (ec) fail(ec.message());
  }
  if (abs == abs.root_path() || abs.filename() == "." || abs.filename() == "..")
    fail("the root directory cannot be replaced as a set; give a directory of its own");
  parent_ = abs.parent_path().string();
  name_ = abs.filename().string();

  fs::create_directories(parent_, ec);
  if (ec) fail("cannot create " + parent_ + ": " + ec.message());
  struct statfs fsInfo {};
  if (::statfs(parent_.c_str(), &fsInfo) == 0)
    if (const char* kind = virtualFilesystem(long(fsInfo.f_type)))
      fail(std::string("it is in a virtual filesystem (") + kind + ") that holds no ordinary files");
  struct stat st {}, up {};
  const std::string full = abs.string();
  if (::lstat(full.c_str(), &st) == 0) {
    if (!S_ISDIR(st.st_mode)) fail("it exists and is not a directory");
    if (::stat(parent_.c_str(), &up) == 0 && up.st_dev != st.st_dev)
      fail("it is a mount point (another filesystem than " + parent_ +
           "), which cannot be replaced as a set; give a directory inside it");
    std::error_code cwdError;
    const fs::path cwd = fs::current_path(cwdError);
    const fs::path canonicalDir = fs::canonical(full, cwdError);
    if (!cwdError) {
      auto [a, b] = std::mismatch(canonicalDir.begin(), canonicalDir.end(), cwd.begin(), cwd.end());
      if (a == canonicalDir.end())
        fail("it is the current directory or contains it, which a bake replaces as a whole; give another --out");
    }
  } else if (errno != ENOENT) {
    fail(errnoText(errno));
  }

  const std::string lockPath = (fs::path(parent_) / ("." + name_ + ".lock")).string();
  lockFd_ = ::open(lockPath.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lockFd_ < 0) fail("cannot create the lock file " + lockPath + ": " + errnoText(errno));
  if (::flock(lockFd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(lockFd_);
    lockFd_ = -1;
    if (err != EWOULDBLOCK) fail("cannot lock " + lockPath + ": " + errnoText(err));
    // The holder writes its pid just after taking the lock: give it a moment to.
    long pid = lockOwner(lockPath);
    for (int tries = 0; pid == 0 && tries < 50; ++tries) {
      ::usleep(2000);
      pid = lockOwner(lockPath);
    }
    throw InputError("--out: " + dir_ + ": another bake" + (pid ? " (pid " + std::to_string(pid) + ")" : "") +
                     " is writing into this output directory (it holds " + lockPath +
                     "); wait for it to finish or give another --out");
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(lockFd_, 0) != 0 || ::pwrite(lockFd_, pid.data(), pid.size(), 0) != ssize_t(pid.size())) {
    // The pid is only for the message above; the lock holds without it.
  }
  // Under the lock no other bake writes here: stages of a bake that was killed are garbage.
  const std::string stalePrefix = "." + name_ + ".tmp-";
  for (const auto& entry : fs::directory_iterator(parent_, ec))
    if (entry.path().filename().string().rfind(stalePrefix, 0) == 0) fs::remove_all(entry.path(), ec);
}

std::string OutputSet::prepareLive(const std::string& name) {
  const std::string full = (fs::path(parent_) / name_).string();
  std::error_code ec;
  if (live_.empty() && !fs::exists(full, ec)) {
    if (::mkdir(full.c_str(), 0755) != 0 && errno != EEXIST)
      throw RuntimeError(dir_ + ": cannot create the output directory for a snapshot: " + errnoText(errno));
    createdDir_ = true;
  }
  const std::string target = finalPath(name);
  for (const auto& [n, existed] : live_)
    if (n == name) return target;
  struct stat st {};
  const bool existed = ::lstat(target.c_str(), &st) == 0 && S_ISREG(st.st_mode);
  if (existed) {
    if (liveBackup_.empty()) {
      std::string templ = (fs::path(parent_) / ("." + name_ + ".tmp-snap-XXXXXX")).string();
      if (!::mkdtemp(templ.data()))
        throw RuntimeError(dir_ + ": cannot create " + templ + " to keep the old outputs: " + errnoText(errno));
      liveBackup_ = templ;
    }
    const fs::path kept = fs::path(liveBackup_) / name;
    if (::link(target.c_str(), kept.c_str()) != 0) fs::copy_file(target, kept, ec);
    if (ec) throw RuntimeError(dir_ + ": cannot keep " + target + " aside for a snapshot: " + ec.message());
  }
  live_.emplace_back(name, existed);
  return target;
}

void OutputSet::restoreLive() {
  std::error_code ec;
  for (const auto& [name, existed] : live_) {
    const std::string target = finalPath(name);
    if (existed) std::rename((fs::path(liveBackup_) / name).c_str(), target.c_str());
    else ::unlink(target.c_str());
  }
  if (createdDir_) ::rmdir((fs::path(parent_) / name_).c_str());  // only if nothing else is in it
}

OutputSet::~OutputSet() {
  if (!committed_) restoreLive();
  if (!liveBackup_.empty()) {
    std::error_code ec;
    fs::remove_all(liveBackup_, ec);
  }
  if (!stage_.empty()) {
    std::error_code ec;
    fs::remove_all(stage_, ec);
  }
  if (lockFd_ >= 0) ::close(lockFd_);  // releases the flock; the lock file stays (removing it would race)
}

std::string OutputSet::finalPath(const std::string& name) const { return (fs::path(parent_) / name_ / name).string(); }

std::string OutputSet::stagePath(const std::string& name) {
  if (stage_.empty()) {
    std::string templ = (fs::path(parent_) / ("." + name_ + ".tmp-XXXXXX")).string();
    if (!::mkdtemp(templ.data()))
      throw RuntimeError(dir_ + ": cannot create the directory for the new outputs " + templ + ": " + errnoText(errno));
    stage_ = templ;
  }
  return (fs::path(stage_) / name).string();
}

void OutputSet::checkInputs(const std::vector<std::string>& inputs, const std::vector<std::string>& names) const {
  for (const std::string& name : names) {
    const std::string out = finalPath(name);
    struct stat so {};
    const bool outExists = ::stat(out.c_str(), &so) == 0;
    std::error_code ec;
    const fs::path outCanonical = fs::weakly_canonical(out, ec);
    for (const std::string& in : inputs) {
      struct stat si {};
      bool same = outExists && ::stat(in.c_str(), &si) == 0 && si.st_dev == so.st_dev && si.st_ino == so.st_ino;
      std::error_code ec2;
      same = same || (!ec && fs::weakly_canonical(in, ec2) == outCanonical && !ec2);
      if (same)
        throw InputError(in + ": this input is also the output " + out +
                         " of the bake, which would replace it; give another --out or rename the input");
    }
  }
}

void OutputSet::commit(const std::vector<std::string>& owned) {
  if (committed_) throw RuntimeError(dir_ + ": outputs already committed");
  stagePath("");
  const std::string full = (fs::path(parent_) / name_).string();
  std::error_code ec;
  struct stat st {};
  const bool exists = ::lstat(full.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
  std::vector<std::string> movedBack;  // sub-folders of the old set, moved into the new after the swap
  if (exists) {
    // Files of the directory that this bake does not write stay: hard links into the stage
    // (the same inode: no copy, no change of content), so the swap keeps them. An output of an
    // earlier bake that this one did not write (`owned`) goes with the old set.
    for (const auto& entry : fs::directory_iterator(full, ec)) {
      const std::string leaf = entry.path().filename().string();
      const fs::path target = fs::path(stage_) / leaf;
      struct stat written {};
      if (::lstat(target.c_str(), &written) == 0) continue;  // written anew
      if (std::find(owned.begin(), owned.end(), leaf) != owned.end()) continue;  // stale
      ec.clear();
      const fs::file_status status = entry.symlink_status(ec);
      if (status.type() == fs::file_type::directory) {
        movedBack.push_back(leaf);
      } else if (status.type() == fs::file_type::symlink) {
        fs::copy_symlink(entry.path(), target, ec);
      } else if (!ec && ::link(entry.path().c_str(), target.c_str()) != 0) {
        fs::copy_file(entry.path(), target, ec);  // hard links refused (protected_hardlinks): a copy
      }
      if (ec)
        throw RuntimeError(dir_ + ": cannot keep " + entry.path().string() + " in the new set of outputs: " +
                           ec.message() + "; the old outputs are as they were");
    }
  }
  syncDirectory(stage_);
  if (const char* fault = std::getenv("RADIOSITY_FAULT_OUTPUT"); fault && std::string(fault) == "swap")
    throw RuntimeError(dir_ + ": cannot swap the new outputs in: " + errnoText(EIO) +
                       " (injected by RADIOSITY_FAULT_OUTPUT=swap); the old outputs are as they were");
  if (!exists) {
    if (std::rename(stage_.c_str(), full.c_str()) != 0)
      throw RuntimeError(dir_ + ": cannot rename " + stage_ + " into place: " + errnoText(errno));
    stage_.clear();
  } else if (::renameat2(AT_FDCWD, stage_.c_str(), AT_FDCWD, full.c_str(), RENAME_EXCHANGE) != 0) {
    const int err = errno;
    if (err != EINVAL && err != ENOSYS && err != ENOTSUP)
      throw RuntimeError(dir_ + ": cannot swap the new outputs in (renameat2 " + stage_ + " <-> " + full +
                         "): " + errnoText(err) + "; the old outputs are as they were");
    // No exchange on this filesystem: the old set aside, then the new in (DIR briefly absent).
    const std::string aside = stage_ + ".old";
    if (std::rename(full.c_str(), aside.c_str()) != 0)
      throw RuntimeError(dir_ + ": cannot move the old outputs aside to " + aside + ": " + errnoText(errno) +
                         "; they are as they were");
    if (std::rename(stage_.c_str(), full.c_str()) != 0) {
      const int err2 = errno;
      std::rename(aside.c_str(), full.c_str());
      throw RuntimeError(dir_ + ": cannot rename " + stage_ + " into place: " + errnoText(err2) +
                         "; the old outputs were put back");
    }
    stage_ = aside;
  }
  // stage_ (if set) now holds the old set: its sub-folders go to the new one, the rest away.
  for (const std::string& leaf : movedBack)
    std::rename((fs::path(stage_) / leaf).c_str(), (fs::path(full) / leaf).c_str());
  if (!stage_.empty()) fs::remove_all(stage_, ec);
  stage_.clear();
  syncDirectory(parent_);
  committed_ = true;
}

}  // namespace rad
