// Output locations that cannot take the output: each is refused before rendering (exit 2),
// naming --out, and leaves what was there as it was.
#include "hostile_case.h"

namespace camsim::hostile {

void outputCases(std::vector<Case>& v) {
  const std::pair<std::string, std::string> scene{"scene.yaml", kScene};
  const std::string render = "render scene.yaml --out ";
  v.push_back({"out_is_a_file", "output", {scene, {"afile", "x"}}, render + "afile", 2,
               {"--out afile: ", "exists and is not a folder"}});
  v.push_back({"out_below_a_file", "output", {scene, {"afile", "x"}}, render + "afile/sub", 2,
               {"--out afile/sub: ", "is not a folder, so"}});
  v.push_back({"out_deep_below_a_file", "output", {scene, {"afile", "x"}}, render + "afile/a/b/c", 2,
               {"--out afile/a/b/c: ", "is not a folder, so"}});
  v.push_back({"out_is_a_folder_of_other_files", "output", {scene, {"keep/thesis.tex", "years of work"}},
               render + "keep", 2, {"--out keep: ", "holds no camsim output", "refusing to replace it"}});
  v.push_back({"out_is_the_working_folder", "output", {scene}, render + ".", 2,
               {"--out .: ", "holds no camsim output"}});
  v.push_back({"out_is_the_root", "output", {scene}, render + "/", 2, {"--out /: ", "the root folder"}});
  v.push_back({"out_is_empty", "output", {scene}, render + "''", 2, {"--out : ", "empty"}});
  v.push_back({"out_name_too_long", "output", {scene}, render + std::string(250, 'x'), 2,
               {"the folder name is too long (250 bytes"}});
  v.push_back({"out_is_dev_null", "output", {scene}, render + "/dev/null", 2,
               {"--out /dev/null: ", "exists and is not a folder"}});
  v.push_back({"out_is_a_fifo", "output", {scene}, render + "pipe", 2, {"--out pipe: ", "exists and is not a folder"},
               "mkfifo pipe"});
  v.push_back({"out_is_a_symlink_loop", "output", {scene}, render + "loop", 2,
               {"--out loop: ", "symbolic link"}, "ln -s loop loop"});
  v.push_back({"out_is_a_dangling_symlink", "output", {scene}, render + "link", 2,
               {"--out link: ", "symbolic link"}, "ln -s nowhere/x link"});
  v.push_back({"out_in_proc", "output", {scene}, render + "/proc/camsim_out", 2, {"--out /proc/camsim_out: "}});
  v.push_back({"out_is_a_mount_point", "output", {scene}, render + "mnt", 2,
               {"--out mnt: ", "another file system"}, "mkdir mnt && mount -t tmpfs none mnt", "umount mnt"});
  v.push_back({"out_on_a_read_only_file_system", "output", {scene}, render + "ro/x", 2,
               {"--out ro/x: ", "not writable"}, "mkdir ro && mount -t tmpfs -o ro none ro", "umount ro"});
  v.push_back({"converge_out_is_a_file", "output", {scene, {"afile", "x"}},
               "converge scene.yaml --max-spp 2 --out afile", 2, {"--out afile: ", "exists and is not a folder"}});
  v.push_back({"characterize_out_is_a_file", "output", {scene, {"afile", "x"}},
               "characterize scene.yaml --steps 50 --out afile", 2, {"--out afile: ", "exists and is not a folder"}});
  v.push_back({"characterize_out_is_a_folder_of_other_files", "output", {scene, {"keep/notes.txt", "x"}},
               "characterize scene.yaml --steps 50 --out keep", 2, {"--out keep: ", "refusing to replace it"}});
}

}  // namespace camsim::hostile
