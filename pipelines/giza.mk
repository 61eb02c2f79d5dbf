# The Giza scene (../shared/data/giza): two Pleiades crops with RPCs -> views, a model of the Great Pyramid from
# its public figures, registration (per-view image shift and one 3D translation of the model), registered item
# buffers and overlays, DSM and orthoimages as GeoTIFFs. -j safe; `make -n` is a dry run.
#   make -f pipelines/giza.mk OUT=giza-out
SHELL := bash
.SHELLFLAGS := -eu -o pipefail -c
.DELETE_ON_ERROR:
MAKEFLAGS += --warn-undefined-variables --no-builtin-rules
.SUFFIXES:

BIN ?= build
DATA ?= ../shared/data/giza
OUT ?= giza-out
# Khufu: base centre below the apex, side, present height, face slope; the base's ellipsoidal height is a
# first guess (about 60 m above sea level + 15 m of geoid) that the registration corrects.
LAT ?= 29.97917
LON ?= 31.13417
BASE_HEIGHT ?= 75
SIDE ?= 230.3
HEIGHT ?= 138.5
SLOPE_DEG ?= 51.84
GROUND ?= 700
RADIUS ?= 40
CELL ?= 0.5
UTC1 ?= 2013-02-08T08:36:09.1Z
UTC2 ?= 2013-02-08T08:36:00Z

.PHONY: all
all: $(OUT)/itembuf.jsonl $(OUT)/dsm.tif $(OUT)/ortho-img1.tif $(OUT)/ortho-img2.tif

$(OUT)/views.jsonl:
	mkdir -p $(OUT)
	$(BIN)/tools/umbra-import-rpc $(DATA)/img1.tif $(DATA)/img2.tif --utc $(UTC1) --utc $(UTC2) -o $@

$(OUT)/pyramid.ply $(OUT)/frame.json &:
	mkdir -p $(OUT)
	$(BIN)/tools/umbra-make-pyramid --lat $(LAT) --lon $(LON) --base-height $(BASE_HEIGHT) --side $(SIDE) \
	  --height $(HEIGHT) --slope-deg $(SLOPE_DEG) --ground $(GROUND) -o $(OUT)/pyramid.ply --frame-out $(OUT)/frame.json

$(OUT)/registered.jsonl $(OUT)/pyramid-registered.ply $(OUT)/registration.json &: $(OUT)/views.jsonl $(OUT)/pyramid.ply $(OUT)/frame.json
	$(BIN)/tools/umbra-register --views $(OUT)/views.jsonl --mesh $(OUT)/pyramid.ply --frame $(OUT)/frame.json \
	  --radius $(RADIUS) -o $(OUT)/registered.jsonl --mesh-out $(OUT)/pyramid-registered.ply --report $(OUT)/registration.json

# Item buffers of the nominal model through the corrected RPCs, with overlays and the residual check.
$(OUT)/itembuf.jsonl: $(OUT)/registered.jsonl $(OUT)/frame.json
	$(BIN)/tools/umbra-itembuf --views $< --mesh $(OUT)/pyramid.ply --frame $(OUT)/frame.json \
	  --out-dir $(OUT)/buffers --register --radius 5 --overlays > $@.tmp
	mv $@.tmp $@

$(OUT)/dsm.tif: $(OUT)/pyramid-registered.ply $(OUT)/frame.json
	$(BIN)/tools/umbra-ortho --mesh $< --frame $(OUT)/frame.json --cell $(CELL) --dsm $@ > $(OUT)/dsm.json

$(OUT)/ortho-%.tif: $(OUT)/pyramid-registered.ply $(OUT)/frame.json $(OUT)/views.jsonl
	$(BIN)/tools/umbra-ortho --mesh $< --frame $(OUT)/frame.json --cell $(CELL) \
	  --views $(OUT)/views.jsonl --view $*.tif --ortho $@ > $(OUT)/ortho-$*.json
