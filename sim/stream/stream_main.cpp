// ogpoe-stream: online learning from a CSV stream, evaluated on a test CSV (docs/stream.md).
#include <cstdio>
#include <string>

#include "shape_table.hpp"
#include "stream_io.hpp"

int main(int argc, char** argv) {
  StreamArgs args;
  std::string error;
  bool help = false;
  if (!parse_stream_args(argc, argv, args, error, help)) {
    std::fprintf(stderr, "ogpoe-stream: %s\n", error.c_str());
    return 2;
  }
  if (help) {
    std::fputs(stream_usage(), stdout);
    return 0;
  }
  const int R = static_cast<int>(args.targets.size());
  const StreamShape* shape = nullptr;
  for (const StreamShape& s : kStreamShapes)
    if (s.D == args.dim && s.M == args.M && s.R == R) shape = &s;
  if (shape == nullptr) {
    std::string list;
    for (const StreamShape& s : kStreamShapes)
      list += (list.empty() ? "" : " ") + std::to_string(s.D) + "x" + std::to_string(s.M) + "x" +
              std::to_string(s.R);
    std::fprintf(stderr,
                 "ogpoe-stream: shape D=%d M=%d R=%d is not built in; built shapes (DxMxR): %s "
                 "(add it to the CMake cache variable OGPOE_STREAM_SHAPES)\n",
                 args.dim, args.M, R, list.c_str());
    return 2;
  }
  StreamData data;
  if (!load_stream_data(args, data, error)) {
    std::fprintf(stderr, "ogpoe-stream: %s\n", error.c_str());
    return 2;
  }
  return shape->run(args, data);
}
