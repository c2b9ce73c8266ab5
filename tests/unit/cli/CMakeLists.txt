# SPDX-License-Identifier: MIT
fabmark_test(cli_bench_test SOURCES bench_rig_test.cpp LIBS fabmark_cli_bench)
