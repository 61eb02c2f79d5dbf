# The Giza scene (../shared/data/giza): two Pleiades crops with RPCs -> views, a model of the Great Pyramid from
# its public figures, registration (per-view image shift and one 3D translation of the model), registered item
# buffers and overlays, DSM and orthoimages as GeoTIFFs. -j safe; `make -n` is a dry run.
#   make -f pipelines/giza.mk OUT=giza-out
include $(dir $(lastword $(MAKEFILE_LIST)))common.mk
.SECONDARY:

BIN ?= build
DATA ?= ../shared/data/giza
OUT ?= giza-out
# Khufu: base centre below the apex, side, present height, face slope; the base's ellipsoidal height is a
# first guess (about 60 m above sea level + 15 m of geoid) that the registration corrects. The side is 227.5 m,
# not the textbook 230.3 m (the original, cased base): `make side-sweep` registers pyramids of several sides and
# 227.5 gives the best crease residuals and shadow agreement in both views (the casing is gone today).
LAT ?= 29.97917
LON ?= 31.13417
BASE_HEIGHT ?= 75
SIDE ?= 227.5
HEIGHT ?= 138.5
SLOPE_DEG ?= 51.84
GROUND ?= 700
RADIUS ?= 40
CELL ?= 0.5
# Acquisition times: the products' own (GDAL metadata IMAGING_DATE + IMAGING_TIME: 08:36:09.1Z and
# 08:36:01.3Z); UTC1=... UTC2=... give others.
UTC1 ?=
UTC2 ?=

.PHONY: all side-sweep
all: $(OUT)/itembuf.jsonl $(OUT)/dsm.tif $(OUT)/ortho-img1.tif $(OUT)/ortho-img2.tif $(OUT)/shadows.jsonl \
     $(OUT)/albedo-img1.json $(OUT)/albedo-img2.json $(OUT)/render/img2-from-img1.json \
     $(OUT)/render/img1-relit-from-img1.json $(OUT)/render/img1-relit-from-img2.json \
     $(OUT)/render/img1-west.json $(OUT)/render/img1-grazing.json \
     $(OUT)/registration.json $(OUT)/dsm.json $(OUT)/render/img1-relit-terms-from-img2.json

$(OUT)/views.jsonl:
	mkdir -p $(OUT)
	$(BIN)/tools/umbra-import-rpc $(DATA)/img1.tif $(DATA)/img2.tif $(if $(UTC1),--utc $(UTC1) --utc $(UTC2)) -o $@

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

$(OUT)/dsm.tif $(OUT)/dsm.json &: $(OUT)/pyramid-registered.ply $(OUT)/frame.json
	$(BIN)/tools/umbra-ortho --mesh $< --frame $(OUT)/frame.json --cell $(CELL) --dsm $(OUT)/dsm.tif > $(OUT)/dsm.json.tmp
	mv $(OUT)/dsm.json.tmp $(OUT)/dsm.json

$(OUT)/ortho-%.tif $(OUT)/ortho-%.json: $(OUT)/pyramid-registered.ply $(OUT)/frame.json $(OUT)/views.jsonl
	$(BIN)/tools/umbra-ortho --mesh $< --frame $(OUT)/frame.json --cell $(CELL) \
	  --views $(OUT)/views.jsonl --view $*.tif --ortho $(OUT)/ortho-$*.tif > $(OUT)/ortho-$*.json.tmp
	mv $(OUT)/ortho-$*.json.tmp $(OUT)/ortho-$*.json

# Shadow buffers under the acquisition's sun (from the views' times) and the pyramid's cast shadow on the ground
# against each image's dark region.
$(OUT)/shadows.jsonl: $(OUT)/registered.jsonl $(OUT)/pyramid.ply $(OUT)/frame.json
	$(BIN)/tools/umbra-shadowbuf --views $< --mesh $(OUT)/pyramid.ply --frame $(OUT)/frame.json \
	  --out-dir $(OUT)/shadows --compare 0 > $@.tmp
	mv $@.tmp $@

# Registration score, crease residuals (strong edges, px) and shadow IoU per view for pyramids of several sides.
SIDES ?= 223 225.5 226.5 227.5 228.5 230.3
side-sweep: $(OUT)/views.jsonl
	for side in $(SIDES); do \
	  d=$(OUT)/sweep/$$side; mkdir -p $$d; \
	  $(BIN)/tools/umbra-make-pyramid --lat $(LAT) --lon $(LON) --base-height $(BASE_HEIGHT) --side $$side \
	    --height $(HEIGHT) --slope-deg $(SLOPE_DEG) --ground $(GROUND) -o $$d/p.ply --frame-out $$d/f.json 2>/dev/null; \
	  $(BIN)/tools/umbra-register --views $(OUT)/views.jsonl --mesh $$d/p.ply --frame $$d/f.json --radius $(RADIUS) \
	    -o $$d/r.jsonl --report $$d/r.json 2>/dev/null; \
	  $(BIN)/tools/umbra-shadowbuf --views $$d/r.jsonl --mesh $$d/p.ply --frame $$d/f.json --out-dir $$d/sh \
	    --compare 0 > $$d/shadows.jsonl; \
	  echo "$$side $$(jq -r '[.views[] | .best_score, .edge_residuals_after_translation.creases.strong_within_3px.median_abs_px] | @tsv' $$d/r.json) $$(jq -r .compare.iou $$d/shadows.jsonl | paste -sd' ')"; \
	done | tee $(OUT)/side-sweep.txt

# Lighting coefficients fitted on each image (sunlit and shady sand next to each other), then the pseudo-albedo
# with the shadows removed, its check (shaded against sunlit ground and faces) and PNG previews on one stretch.
$(OUT)/light-%.json: $(OUT)/registered.jsonl $(OUT)/pyramid.ply $(OUT)/frame.json
	$(BIN)/tools/umbra-fit-light --views $< --view $*.tif --mesh $(OUT)/pyramid.ply --frame $(OUT)/frame.json -o $@

$(OUT)/albedo-%.json: $(OUT)/light-%.json $(OUT)/registered.jsonl $(OUT)/pyramid.ply $(OUT)/frame.json
	$(BIN)/tools/umbra-albedo --views $(OUT)/registered.jsonl --view $*.tif --mesh $(OUT)/pyramid.ply --frame $(OUT)/frame.json \
	  --light $< --out-dir $(OUT)/albedo --check --sky-view > $@.tmp
	mv $@.tmp $@

# The light beyond the paper's on the real photos (docs/light.md): sky visibility and two bounces. The products
# state no white level and the pyramid has no wall to pin it: `--white fit` finds no evidence of bounced light
# there (its best level is the bracket's end) and says so. The fallback names the sunlit sand's reflectance
# instead, an assumption (SAND_REFLECTANCE; desert sand and limestone rubble are 0.3-0.4). View 1 relit under its
# own sun from view 2's pseudo-albedo, scored in sun and in shade (compare.light_classes), beside the paper's model with
# the "up" sky term (render/img1-relit-from-img2.json).
SAND_REFLECTANCE ?= 0.35
WHITE ?= ground:$(SAND_REFLECTANCE)
LIGHT_TERMS ?= --sky rays --bounces 2
SCENE_ARGS = --mesh $(OUT)/pyramid.ply --frame $(OUT)/frame.json --sky-cache $(OUT)/sky-cache
$(OUT)/light-terms-%.json: $(OUT)/registered.jsonl $(OUT)/pyramid.ply $(OUT)/frame.json
	$(BIN)/tools/umbra-fit-light --views $< --view $*.tif $(SCENE_ARGS) $(LIGHT_TERMS) --white $(WHITE) -o $@.tmp
	mv $@.tmp $@
$(OUT)/albedo-terms-%.json: $(OUT)/light-terms-%.json $(OUT)/registered.jsonl
	$(BIN)/tools/umbra-albedo --views $(OUT)/registered.jsonl --view $*.tif $(SCENE_ARGS) --light $< --out-dir $(OUT)/albedo-terms \
	  --check > $@.tmp
	mv $@.tmp $@
$(OUT)/render/img1-relit-terms-from-%.json: $(OUT)/albedo-terms-img1.json $(OUT)/albedo-terms-img2.json
	mkdir -p $(OUT)/render
	$(BIN)/tools/umbra-render --views $(OUT)/registered.jsonl $(SCENE_ARGS) --like img1.tif --only $*.tif \
	  --albedo-dir $(OUT)/albedo-terms --light $(OUT)/light-terms-img1.json -o $(OUT)/render/img1-relit-terms-from-$*.tif \
	  --compare img1.tif --truth shading,mask --previews --stats > $@.tmp
	mv $@.tmp $@

# New views (umbra-render): view 2's RPC camera textured from view 1 alone, compared with the real view 2 (same
# light: 9 s apart); view 1 relit under its own sun with its fitted light, from its own pseudo-albedo and from
# view 2's, compared with the real view 1; then view 1 under an afternoon sun from the west (azimuth 240, elevation
# 40 degrees) and a grazing one (azimuth 250, elevation 5): the shadows move to the east. Float GeoTIFFs with RPC.
RENDER = $(BIN)/tools/umbra-render --views $(OUT)/registered.jsonl --mesh $(OUT)/pyramid.ply --frame $(OUT)/frame.json
WEST_SUN ?= -0.663 -0.383 0.643
GRAZING_SUN ?= -0.936 -0.341 0.0872
$(OUT)/render/img2-from-img1.json: $(OUT)/registered.jsonl $(OUT)/pyramid.ply $(OUT)/frame.json
	mkdir -p $(OUT)/render
	$(RENDER) --like img2.tif --only img1.tif -o $(OUT)/render/img2-from-img1.tif --compare img2.tif \
	  --truth source,mask --previews --stats > $@.tmp
	mv $@.tmp $@
$(OUT)/render/img1-relit-from-%.json: $(OUT)/albedo-img1.json $(OUT)/albedo-img2.json
	mkdir -p $(OUT)/render
	$(RENDER) --like img1.tif --only $*.tif --albedo-dir $(OUT)/albedo --light $(OUT)/light-img1.json --sky-view \
	  -o $(OUT)/render/img1-relit-from-$*.tif --compare img1.tif --truth shading,mask --previews --stats > $@.tmp
	mv $@.tmp $@
$(OUT)/render/img1-west.json $(OUT)/render/img1-grazing.json: $(OUT)/render/img1-%.json: $(OUT)/albedo-img1.json $(OUT)/albedo-img2.json
	mkdir -p $(OUT)/render
	$(RENDER) --like img1.tif --albedo-dir $(OUT)/albedo --light $(OUT)/light-img1.json --sky-view \
	  --toward-sun $(if $(filter west,$*),$(WEST_SUN),$(GRAZING_SUN)) -o $(OUT)/render/img1-$*.tif \
	  --truth shading --previews --stats > $@.tmp
	mv $@.tmp $@
