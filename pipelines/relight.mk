# A scene under a new sun: pseudo-albedo of every real view (umbra-albedo, with the light fitted by
# umbra-fit-light), then the new view(s) rendered from it with shadow rays toward the new sun: OUT/relit.png for
# a NEW file of one view, OUT/relit/NAME.png per view for several.
# Settings of a scene in variables; -j safe; `make -n` is a dry run.
#   make -f pipelines/relight.mk VIEWS=views.jsonl MESH=mesh.ply LIGHT=light.json SUN_FILE=sun.json \
#        NEW_SUN="0.6 0.5 0.6" NEW=new.jsonl OUT=out
# The real images' sun: SUN_FILE (umbra-sun's JSON, or a measured sun), SUN="x y z", or neither (each view's
# utc_time in FRAME).
include $(dir $(lastword $(MAKEFILE_LIST)))common.mk

BIN ?= build
VIEWS ?= views.jsonl
MESH ?= mesh.ply
LIGHT ?= light.json
NEW ?= new.jsonl
OUT ?= relight-out
FRAME ?=
SUN ?=
SUN_FILE ?=
NEW_SUN ?=
SUN_FILE ?=
ALBEDO_ARGS ?=
RENDER_ARGS ?=
TRUTH ?= all
FRAME_ARG := $(if $(FRAME),--frame $(FRAME),)
SUN_ARG := $(if $(SUN_FILE),--sun $(SUN_FILE),$(if $(SUN),--toward-sun $(SUN),))
NEW_SUN_ARG := $(if $(NEW_SUN),--toward-sun $(NEW_SUN),)
NAMES := $(shell jq -r 'select(.image != "") | .name' $(VIEWS) 2>/dev/null)
STEMS := $(basename $(NAMES))
NEW_COUNT := $(shell jq -s length $(NEW) 2>/dev/null)
NEW_OUT := $(if $(filter-out 0 1,$(NEW_COUNT)),--sequence --out-dir $(OUT)/relit,-o $(OUT)/relit.png)

.PHONY: all albedo
all: $(OUT)/relit.json
albedo: $(STEMS:%=$(OUT)/albedo/%.albedo.json)

# One pseudo-albedo per real view (each under its own sun: the same SUN, or each view's time).
$(OUT)/albedo/%.albedo.json: $(VIEWS) $(MESH) $(LIGHT) $(SUN_FILE)
	mkdir -p $(OUT)/albedo
	$(BIN)/tools/umbra-albedo --views $(VIEWS) --view $(filter $*.%,$(NAMES)) --mesh $(MESH) $(FRAME_ARG) $(SUN_ARG) \
	  --light $(LIGHT) --out-dir $(OUT)/albedo $(ALBEDO_ARGS) > $@.tmp
	mv $@.tmp $@

$(OUT)/relit.json: $(STEMS:%=$(OUT)/albedo/%.albedo.json) $(NEW)
	$(BIN)/tools/umbra-render --views $(VIEWS) --mesh $(MESH) $(FRAME_ARG) --new $(NEW) --albedo-dir $(OUT)/albedo \
	  --light $(LIGHT) $(NEW_SUN_ARG) $(NEW_OUT) --truth $(TRUTH) --previews --stats $(RENDER_ARGS) > $@.tmp
	mv $@.tmp $@
