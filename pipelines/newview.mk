# A new view of a scene under the real light: umbra-render textures the new camera(s) from the real images:
# OUT/newview.png for a NEW file of one view, OUT/new/NAME.png per view for several (one process, the sources
# loaded once). Settings of a scene in variables; -j safe; `make -n` is a dry run.
#   make -f pipelines/newview.mk VIEWS=views.jsonl MESH=mesh.ply NEW=new.jsonl OUT=out
#   make -f pipelines/newview.mk VIEWS=views.jsonl MESH=mesh.ply OUT=out loo     # leave-one-out check
include $(dir $(lastword $(MAKEFILE_LIST)))common.mk

BIN ?= build
VIEWS ?= views.jsonl
MESH ?= mesh.ply
NEW ?= new.jsonl
OUT ?= newview-out
FRAME ?=
TRUTH ?= depth,normal,face,object,source,mask
RENDER_ARGS ?=
FRAME_ARG := $(if $(FRAME),--frame $(FRAME),)
NEW_COUNT := $(shell jq -s length $(NEW) 2>/dev/null)
NEW_OUT := $(if $(filter-out 0 1,$(NEW_COUNT)),--sequence --out-dir $(OUT)/new,-o $(OUT)/newview.png)

.PHONY: all loo
all: $(OUT)/newview.json

$(OUT)/newview.json: $(VIEWS) $(MESH) $(NEW)
	mkdir -p $(OUT)
	$(BIN)/tools/umbra-render --views $(VIEWS) --mesh $(MESH) $(FRAME_ARG) --new $(NEW) $(NEW_OUT) \
	  --truth $(TRUTH) --previews --stats $(RENDER_ARGS) > $@.tmp
	mv $@.tmp $@

loo: $(OUT)/leave-one-out.jsonl
$(OUT)/leave-one-out.jsonl: $(VIEWS) $(MESH)
	$(BIN)/tools/umbra-render --views $(VIEWS) --mesh $(MESH) $(FRAME_ARG) --leave-one-out --out-dir $(OUT)/loo \
	  --stats $(RENDER_ARGS) > $@.tmp
	mv $@.tmp $@
	@tail -1 $@ | jq -c '{median_ncc, median_baseline_ncc}'
