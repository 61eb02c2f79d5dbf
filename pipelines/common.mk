# What every pipeline starts with: bash with errors fatal (pipes too), no half-made target left behind after a
# failed recipe, undefined variables reported, no built-in rules. Included as
#   include $(dir $(lastword $(MAKEFILE_LIST)))common.mk
SHELL := bash
.SHELLFLAGS := -eu -o pipefail -c
.DELETE_ON_ERROR:
MAKEFLAGS += --warn-undefined-variables --no-builtin-rules
.SUFFIXES:
