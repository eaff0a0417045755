// The output directory of a bake, replaced as a set: a reader sees the complete old set of
// files or the complete new one, never a mix, and two bakes never write into one directory.
//
//   - Locked: flock on ".NAME.lock" beside DIR (beside, not inside, so the lock survives the
//     swap). A second bake into DIR fails at once (InputError, exit 2) naming the first's pid.
//   - Staged: every output is written into a fresh ".NAME.tmp-XXXXXX" beside DIR (same
//     filesystem, so renames are atomic). commit() links the files of DIR that the bake does
//     not write (an audit.json, the user's own files) into the stage, except those named among
//     the bake's own outputs (a lightmap.exr of an earlier --lightmap bake: stale now, so it
//     goes with the old set), then swaps stage and DIR
//     in one renameat2(RENAME_EXCHANGE) and removes the old set. Where the filesystem cannot
//     exchange, DIR is renamed aside and the stage renamed in: a reader may then briefly find
//     no DIR, still never a mix. Any failure before the swap leaves DIR as it was.
//   - No output may be an input: an input file (scene, OBJ) at an output's path is refused
//     before any work.
// Nothing here is left behind by a failure: the destructor removes the stage; a stage left by
// a killed bake is removed by the next bake that takes the lock.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "output/output.h"

namespace rad {

class OutputSet {
 public:
  // Creates DIR's parent if needed and takes the lock. Throws InputError (exit 2) when DIR
  // cannot be an output directory (not a directory, a mount point, a directory in a virtual
  // filesystem, or the current directory or one above it) or another bake holds it.
  explicit OutputSet(std::string dir);
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  // Throws InputError when an input file is at the final path of one of `names` (compared by
  // file identity and by path, so "./x" and a hard link count too).
  void checkInputs(const std::vector<std::string>& inputs, const std::vector<std::string>& names) const;

  // Creates the stage (once); returns the stage path of output `name`. Throws RuntimeError.
  std::string stagePath(const std::string& name);
  // The final path of output `name`: DIR/name.
  std::string finalPath(const std::string& name) const;

  // A snapshot during the bake: `write` fills an AtomicFile at DIR/name (a hidden temporary in
  // DIR), which is then renamed over DIR/name, so a reader of DIR/name always finds a complete
  // file. The set contract still holds: DIR/name as it was before the first snapshot is kept
  // aside (a hard link in ".NAME.tmp-snap-XXXXXX" beside DIR), and if the set is never committed
  // the destructor puts it back (or removes the snapshot, and DIR if the snapshot created it).
  // commit() swaps the whole new set in over the snapshots. Throws RuntimeError.
  template <class Write>
  void writeLive(const std::string& name, Write&& write) {
    AtomicFile file(prepareLive(name));
    write(file);
    file.commit();
  }

  // Swaps the staged set in. A file of DIR that this set did not write stays, unless its name
  // is in `owned` (the names this kind of run may write): then it is an earlier run's output
  // that this one left out, and it goes. Throws RuntimeError (DIR unchanged) when it cannot.
  // RADIOSITY_FAULT_OUTPUT=swap (a test hook) makes the swap fail as a rename would.
  void commit(const std::vector<std::string>& owned = {});

  const std::string& dir() const { return dir_; }

 private:
  std::string prepareLive(const std::string& name);  // keeps DIR/name aside once; returns its path
  void restoreLive();                                // undoes the snapshots (no commit)
  std::string liveBackup_;                           // where DIR's files are kept aside, once made
  std::vector<std::pair<std::string, bool>> live_;   // snapshot names, whether DIR had the file
  bool createdDir_ = false;                          // the first snapshot created DIR

  std::string dir_;      // as given
  std::string parent_;   // DIR's parent directory
  std::string name_;     // DIR's last component
  std::string stage_;    // the stage, once created
  int lockFd_ = -1;
  bool committed_ = false;
};

// The pid recorded in a lock file, 0 if none (for messages and tests).
long lockOwner(const std::string& lockPath);

}  // namespace rad
