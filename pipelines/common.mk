# What every pipeline starts with: bash with errors fatal (pipes too), no half-made target left behind after a
# failed recipe, undefined variables reported, no built-in rules. Included as
#   include $(dir $(lastword $(MAKEFILE_LIST)))common.mk
SHELL := bash
.SHELLFLAGS := -eu -o pipefail -c
.DELETE_ON_ERROR:
MAKEFLAGS += --warn-undefined-variables --no-builtin-rules
.SUFFIXES:

# $(call timed,FILE,COMMAND): runs COMMAND and writes its wall-clock seconds to FILE (JSON), for reports that
# give timings per stage. FILE appears whole or not at all (a killed make must not leave a half one behind).
# A rule's side outputs (a tool's report on stdout, its timing) are among its grouped targets (&:), written to
# NAME.tmp and moved last: then a run killed anywhere leaves a target missing, never an empty one, and the
# next make redoes the rule.
timed = t0=$$(date +%s.%N); $(2); t1=$$(date +%s.%N); \
  printf '{"seconds": %s}\n' "$$(awk -v a=$$t0 -v b=$$t1 'BEGIN { printf "%.3f", b - a }')" > $(1).tmp; mv $(1).tmp $(1)
