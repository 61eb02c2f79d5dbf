# The demo pipeline on the project's own sample scene: make the scene, import its COLMAP model and mesh,
# item buffers with the model check. `make -n -f pipelines/sample.mk` shows the steps; -j safe.
SHELL := bash
.SHELLFLAGS := -eu -o pipefail -c
.DELETE_ON_ERROR:
MAKEFLAGS += --warn-undefined-variables --no-builtin-rules
.SUFFIXES:

BIN ?= build
OUT ?= demo-out
SCENE := $(OUT)/scene

.PHONY: all
all: $(OUT)/itembuf.jsonl

$(SCENE)/sparse/points3D.txt $(SCENE)/mesh.obj &:
	$(BIN)/samples/umbra-make-sample $(SCENE)

$(OUT)/views.jsonl $(OUT)/colmap-check.json &: $(SCENE)/sparse/points3D.txt
	$(BIN)/tools/umbra-import-colmap $(SCENE)/sparse --images $(SCENE)/images -o $(OUT)/views.jsonl --check-output $(OUT)/colmap-check.json

$(OUT)/mesh.ply $(OUT)/mesh-report.json &: $(SCENE)/mesh.obj
	$(BIN)/tools/umbra-import-mesh $< -o $(OUT)/mesh.ply --report $(OUT)/mesh-report.json

# One line of JSON per view; buffers and overlays under $(OUT)/buffers.
$(OUT)/itembuf.jsonl: $(OUT)/views.jsonl $(OUT)/mesh.ply
	$(BIN)/tools/umbra-itembuf --views $(OUT)/views.jsonl --mesh $(OUT)/mesh.ply --out-dir $(OUT)/buffers --register --overlays > $@.tmp
	mv $@.tmp $@
	@echo "demo: outputs in $(OUT)/ (overlays: $(OUT)/buffers/*.overlay.png)"
