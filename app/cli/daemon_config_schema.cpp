// SPDX-License-Identifier: MIT
#include "app/cli/daemon_config_schema.hpp"

namespace fabmark::cli {

namespace {

using T = yaml::KeyType;

constexpr yaml::Key kKeys[] = {
    {"rig",
     T::text,
     {},
     "`virtual`",
     "`virtual` (the built-in virtual rig) or a rig file from `fabmark calibrate`: one with a `devices:` section "
     "runs on those devices, one without on the virtual rig it describes"},
    {"rig_file", T::text, {}, "none", "the older spelling of a rig file (`rig: virtual` and `rig_file: PATH`)"},
    {"layout",
     T::text,
     {},
     "the evenly spread layout (virtual rig only)",
     "the printed object's marker layout (`fabmark layout`, `fabmark place`); required on devices"},
    {"further_layouts",
     T::text,
     {},
     "none",
     "further printed objects tracked beside the first, their layout files separated by commas (up to 3; each "
     "layout's `mesh` names its object); each gets its cross-hairs, or with `compensation` its texture"},
    {"object", T::text, {}, "`cone`", "the virtual rig's object: `cone`, `bunny` or a mesh file"},
    {"appearance",
     T::text,
     {},
     "`naive`",
     "the printed markers: `naive`, `smoothing` or `covering` (A(0) of the compensation)"},
    {"rate_hz", T::number, {1, 1000}, "the rig's frame rate", "the loop's rate, Hz"},
    {"seed", T::integer, {0, 1 << 30}, "1", "the virtual rig's sensor noise"},
    {"compensation",
     T::flag,
     {},
     "`false`",
     "closed-loop radiometric compensation (needs a rig file with the projector's model and radiometry)"},
    {"calibration_dir",
     T::text,
     {},
     "the cache directory (`$CACHE_DIRECTORY` under systemd)",
     "where the virtual rig's calibration is cached"},
    {"hold_pose_s", T::number, {0, 60}, "0.5", "keep projecting the last pose this long after losing it, s"},
    {"texture",
     T::text,
     {},
     "`rainbow`",
     "what is shown on the object: `rainbow`, `brick`, `giraffe`, `cheetah`, `checker`, `uniform`, or a picture "
     "(.png, .jpg, .jpeg, or an .mtl / .obj whose material's `map_Kd` names one) mapped by the mesh's texture "
     "coordinates; a path as given (absolute under systemd)"},
    {"specular", T::number, {0, 1}, "0", "a highlight on the texture, lit by the projector (0: matte)"},
    {"viewer",
     T::vector3,
     {},
     "an eye at the projector",
     "where the person looking stands, mm in the IR-left camera's frame: the highlight is where they see it"},
    {"scanout_copy",
     T::text,
     {},
     "none",
     "on devices: a PPM of what the projector scans out (DRM writeback), rewritten every period"},
    {"scanout_copy_period_s", T::number, {0.05, 3600}, "1", "how often the scan-out copy is rewritten, s"},
    {"control_page",
     T::flag,
     {},
     "`false`",
     "serve the control page (choose the texture and the highlight, see the loop live; needs `compensation: true` to "
     "change the look)"},
    {"control_address",
     T::text,
     {},
     "`127.0.0.1`",
     "where the control page listens; any address beyond loopback (`0.0.0.0` for a phone) requires the token"},
    {"control_port", T::integer, {0, 65535}, "8080", "the control page's TCP port (0: any free one, printed at start)"},
    {"control_token_file",
     T::text,
     {},
     "`control-token` in the cache directory",
     "the control page's bearer token (made at first start, mode 0600, printed once); asked for beyond loopback"},
    {"texture_folder",
     T::text,
     {},
     "`textures` in the cache directory",
     "where pictures uploaded on the control page are written (under generated names)"},
    {"capture_cpu",
     T::integer,
     {-1, 1023},
     "-1: any",
     "the CPU the capture thread (IR pairs in, the strobe) is pinned to; on a board, one the kernel's housekeeping "
     "and the control page stay off (toolchain/board/)"},
    {"process_cpu",
     T::integer,
     {-1, 1023},
     "-1: any",
     "the CPU the processing thread (registration, the compensation, the projector's page flips) is pinned to"},
    {"capture_priority",
     T::integer,
     {0, 99},
     "60",
     "the capture thread's SCHED_FIFO priority (0: normal scheduling); above the processing thread's, so a "
     "frame is taken in while the last one is worked on"},
    {"process_priority",
     T::integer,
     {0, 99},
     "55",
     "the processing thread's SCHED_FIFO priority (0: normal scheduling)"},
};

}  // namespace

std::span<const yaml::Key> daemon_config_keys() { return kKeys; }

std::string daemon_config_table() { return yaml::key_table(kKeys); }

}  // namespace fabmark::cli
