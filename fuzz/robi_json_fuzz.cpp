// The ROBI layout's own files: the first input byte picks the file of a simulated scene that the
// rest replaces (a view's pose JSON, GT_world2obj.json, the view list), then the scene is read as
// the commands read it.
#include "scene_fixture.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const char* files[] = {"Ensenso/Depth/DEPTH_view_0.json", "GT_world2obj.json", "Ensenso/list.txt",
                                "Ensenso/StereoPattern/LEFT_view_0.json"};
  const std::string file = files[data[0] % 4];
  return binfuse::fuzz::with_scene_file(file, data + 1, size - 1, binfuse::fuzz::read_scene_like_the_commands);
}
