# The geometric core on the real Sceaux castle scene (../shared/data/sceaux): views, repaired meshes, full
# resolution item buffers, registration scores and overlays for all 11 photos. -j safe; `make -n` is a dry run.
#   make -f pipelines/sceaux.mk MESH=refine
include $(dir $(lastword $(MAKEFILE_LIST)))common.mk

BIN ?= build
DATA ?= ../shared/data/sceaux
OUT ?= sceaux-out
MESH ?= coarse
MESH_FILE := $(if $(filter refine,$(MESH)),$(DATA)/mesh/scene_mesh_refine.ply,$(DATA)/mesh/scene_mesh.ply)

.PHONY: all
all: $(OUT)/itembuf-$(MESH).jsonl $(OUT)/itembuf-$(MESH)-aligned.jsonl $(OUT)/itembuf-$(MESH)-adjusted.jsonl \
     $(OUT)/itembuf-$(MESH)-adjusted-ncc.jsonl $(OUT)/check-text.json \
     $(OUT)/check-binary.json $(OUT)/align-$(MESH).json $(OUT)/adjust-$(MESH).json

$(OUT)/views.jsonl $(OUT)/check-binary.json &:
	mkdir -p $(OUT)
	$(BIN)/tools/umbra-import-colmap $(DATA)/colmap/sparse --images $(DATA)/images -o $(OUT)/views.jsonl --check-output $(OUT)/check-binary.json

$(OUT)/check-text.json:
	mkdir -p $(OUT)
	$(BIN)/tools/umbra-import-colmap $(DATA)/colmap/text --images $(DATA)/images -o $(OUT)/views-text.jsonl --check-output $@
	cmp $(OUT)/views-text.jsonl $(OUT)/views.jsonl

$(OUT)/mesh-$(MESH).ply:
	mkdir -p $(OUT)
	$(BIN)/tools/umbra-import-mesh $(MESH_FILE) -o $@ --report $(OUT)/mesh-$(MESH).json

$(OUT)/itembuf-$(MESH).jsonl: $(OUT)/views.jsonl $(OUT)/mesh-$(MESH).ply
	$(BIN)/tools/umbra-itembuf --views $(OUT)/views.jsonl --mesh $(OUT)/mesh-$(MESH).ply --out-dir $(OUT)/buffers-$(MESH) --register --overlays > $@.tmp
	mv $@.tmp $@

# The data's model was put in the mesh frame from camera centres only; fitting COLMAP's own points to the mesh
# removes the rest (report: motion, point-to-mesh distances, keypoint transfer through the mesh before/after).
$(OUT)/views-aligned-$(MESH).jsonl $(OUT)/align-$(MESH).json &: $(OUT)/mesh-$(MESH).ply
	$(BIN)/tools/umbra-align $(DATA)/colmap/sparse --mesh $(OUT)/mesh-$(MESH).ply --images $(DATA)/images \
	  -o $(OUT)/views-aligned-$(MESH).jsonl --report $(OUT)/align-$(MESH).json

$(OUT)/itembuf-$(MESH)-aligned.jsonl: $(OUT)/views-aligned-$(MESH).jsonl $(OUT)/mesh-$(MESH).ply
	$(BIN)/tools/umbra-itembuf --views $< --mesh $(OUT)/mesh-$(MESH).ply --out-dir $(OUT)/buffers-$(MESH)-aligned --register --overlays > $@.tmp
	mv $@.tmp $@

# The mesh was made by OpenMVS with its own calibration: a similarity cannot remove that. Bundle-adjusting the
# intrinsics, poses and points with the points held to the mesh gives the cameras under which the mesh projects
# where the photos show it (report: intrinsics before/after with standard errors, reprojection, distances).
$(OUT)/views-adjusted-$(MESH).jsonl $(OUT)/adjust-$(MESH).json &: $(OUT)/mesh-$(MESH).ply
	$(BIN)/tools/umbra-align $(DATA)/colmap/sparse --mesh $(OUT)/mesh-$(MESH).ply --images $(DATA)/images --adjust \
	  -o $(OUT)/views-adjusted-$(MESH).jsonl --report $(OUT)/adjust-$(MESH).json

$(OUT)/itembuf-$(MESH)-adjusted.jsonl: $(OUT)/views-adjusted-$(MESH).jsonl $(OUT)/mesh-$(MESH).ply
	$(BIN)/tools/umbra-itembuf --views $< --mesh $(OUT)/mesh-$(MESH).ply --out-dir $(OUT)/buffers-$(MESH)-adjusted --register --overlays > $@.tmp
	mv $@.tmp $@

# The same check with the gradient-magnitude correlation score.
$(OUT)/itembuf-$(MESH)-adjusted-ncc.jsonl: $(OUT)/views-adjusted-$(MESH).jsonl $(OUT)/mesh-$(MESH).ply
	$(BIN)/tools/umbra-itembuf --views $< --mesh $(OUT)/mesh-$(MESH).ply --out-dir $(OUT)/buffers-$(MESH)-adjusted-ncc --register --score ncc > $@.tmp
	mv $@.tmp $@

# A movie of the castle (seed §4.1: "a complete movie with total control over the trajectory of the camera"):
# 60 frames at 1000 x 1000 along the photographers' arc, rising over the middle, looking at the facade, rendered
# in one process from the 11 photos through the adjusted cameras (pipelines/movie.mk); up is the walls' (-z).
MOVIE_KEYS ?= --key -3.08 7.52 1.37 0 0 -0.5 --key 1.23 8.96 0.6 0 0 -0.5 --key 4.95 3.74 1.35 0 0 -0.5
MOVIE_FRAMES ?= 60
MOVIE_SIZE ?= 1000
# Where the item buffers of the adjusted views are already there (the itembuf target above has run), the movie
# reuses them: its setup was 52 s of the 61 s a 6-frame movie takes, most of it casting 11 x 6 M rays. Otherwise
# the first movie casts them into a cache that every later one reads (umbra-render --buffer-cache).
MOVIE_BUFFERS := $(if $(wildcard $(OUT)/itembuf-$(MESH)-adjusted.jsonl),--source-buffers $(OUT)/buffers-$(MESH)-adjusted,--buffer-cache $(OUT)/buffer-cache)
.PHONY: movie
movie: $(OUT)/views-adjusted-$(MESH).jsonl $(OUT)/mesh-$(MESH).ply
	$(MAKE) -f pipelines/movie.mk BIN=$(BIN) VIEWS=$(OUT)/views-adjusted-$(MESH).jsonl MESH=$(OUT)/mesh-$(MESH).ply \
	  KEYS='$(MOVIE_KEYS)' UP='0 0 -1' FRAMES=$(MOVIE_FRAMES) WIDTH=$(MOVIE_SIZE) HEIGHT=$(MOVIE_SIZE) \
	  FOCAL=$$(( $(MOVIE_SIZE) * 9 / 10 )) OUT=$(OUT)/movie RENDER_OPTIONS='$(MOVIE_BUFFERS)'
