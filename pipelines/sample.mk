# The demo pipeline on the project's own sample scene: make the scene, import its COLMAP model and mesh,
# item buffers with the model check. `make -n -f pipelines/sample.mk` shows the steps; -j safe.
include $(dir $(lastword $(MAKEFILE_LIST)))common.mk

BIN ?= build
OUT ?= demo-out
SCENE := $(OUT)/scene

.PHONY: all sample
# With every output of the rules that write several (make looks only at the targets something needs).
all: sample $(OUT)/light/summary.md
# The sample scene's own outputs, without the light model's check against Cycles (which reads test data instead).
sample: $(OUT)/itembuf.jsonl $(OUT)/shadows.jsonl $(OUT)/albedo.jsonl $(OUT)/relit/relit.json $(OUT)/stereo/report.html \
     $(OUT)/relit/shadow-score.json $(OUT)/colmap-check.json $(OUT)/mesh-report.json $(OUT)/stereo/summary.json \
     $(SCENE)/sun.json

$(SCENE)/sparse/points3D.txt $(SCENE)/mesh.obj $(SCENE)/sun.json &:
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

# The real shadows removed: shadow buffers under the sample's sun (its sun file, as umbra-sun writes one), the
# light fitted on view2 (textured ground: one pair per face and 12 px block), its pseudo-albedo with previews
# (albedo/view2.original.png, .albedo.png). umbra-albedo casts its own shadow rays: it needs no shadow buffer.
SUN_FILE := $(SCENE)/sun.json
$(OUT)/shadows.jsonl: $(OUT)/views.jsonl $(OUT)/mesh.ply $(SUN_FILE)
	$(BIN)/tools/umbra-shadowbuf --views $(OUT)/views.jsonl --mesh $(OUT)/mesh.ply --sun $(SUN_FILE) --out-dir $(OUT)/shadows > $@.tmp
	mv $@.tmp $@

$(OUT)/light.json: $(OUT)/views.jsonl $(OUT)/mesh.ply $(SUN_FILE)
	$(BIN)/tools/umbra-fit-light --views $(OUT)/views.jsonl --view view2.png --mesh $(OUT)/mesh.ply --sun $(SUN_FILE) \
	  -o $@

$(OUT)/albedo.jsonl: $(OUT)/light.json
	$(BIN)/tools/umbra-albedo --views $(OUT)/views.jsonl --view view2.png --mesh $(OUT)/mesh.ply --sun $(SUN_FILE) \
	  --light $< --out-dir $(OUT)/albedo > $@.tmp
	mv $@.tmp $@
	@echo "demo: shadows in $(OUT)/shadows/, pseudo-albedo previews in $(OUT)/albedo/"

# The end of the demo: a new view (view1's camera moved 3 units to its right) under a new sun from the east, rendered from the pseudo-albedo of all four photos, with its
# ground truth and PNG previews (relit/relit.png, relit/relit.*.preview.png).
NEW_SUN := 0.6 0.5 0.6
$(OUT)/new.jsonl: $(OUT)/views.jsonl
	jq -c 'select(.name == "view1.png") | .name = "new" | .image = "" | .cam_from_world.translation[0] -= 3' $< > $@.tmp
	mv $@.tmp $@

$(OUT)/relit/relit.json: $(OUT)/light.json $(OUT)/new.jsonl $(OUT)/mesh.ply
	$(MAKE) -f pipelines/relight.mk BIN=$(BIN) VIEWS=$(OUT)/views.jsonl MESH=$(OUT)/mesh.ply LIGHT=$(OUT)/light.json \
	  SUN_FILE=$(SUN_FILE) NEW_SUN="$(NEW_SUN)" NEW=$(OUT)/new.jsonl OUT=$(OUT)/relit
	@echo "demo: relit new view in $(OUT)/relit/relit.png, ground truth beside it (previews: $(OUT)/relit/*.preview.png)"

# The evaluation loop on the sample (pipelines/stereo.mk): a rectified pair 30 m above the scene (the sample placed
# on the ellipsoid by samples/frames/sample-enu.json), OpenCV's SGBM on it, its disparity and DSM scored against
# the model, and the page to look at (stereo/report.html).
$(OUT)/stereo/summary.json $(OUT)/stereo/report.html &: $(OUT)/views.jsonl $(OUT)/mesh.ply
	$(MAKE) -f pipelines/stereo.mk BIN=$(BIN) VIEWS=$(OUT)/views.jsonl MESH=$(OUT)/mesh.ply FRAME=samples/frames/sample-enu.json \
	  OUT=$(OUT)/stereo CELL=0.1 DMIN=-8 DMAX=56 \
	  PLAN='stereo --target 0 0 0 --distance 30 --base-to-height 0.2 --rectified --centred --width 640 --height 480 --focal 600'
	@echo "demo: the evaluation loop's page in $(OUT)/stereo/report.html"

# A shadow detector under test (algorithms/shadow-threshold: Otsu's threshold) on the relit view, scored against
# its shadow truth per object (relit/shadow-score.png: grey lit, blue found, red false alarm, yellow missed).
$(OUT)/relit/shadow-score.json: $(OUT)/relit/relit.json
	$(BIN)/algorithms/shadow-threshold $(OUT)/relit/relit.png -o $(OUT)/relit/relit-shadow-detected.png > /dev/null
	$(BIN)/tools/umbra-eval-shadow --detected $(OUT)/relit/relit-shadow-detected.png --truth $(OUT)/relit/relit.shadow.png \
	  --objects $(OUT)/relit/relit.object.tif --map $(OUT)/relit/shadow-score.png -o $@
	@echo "demo: shadow detector $$(jq -c '{iou, precision, recall}' $@)"

# The light model against a path tracer (pipelines/light-reference.mk on Blender's renders in
# tests/data/light-reference): the paper's model and the one with sky visibility and four bounces (as Cycles), each fitted on
# five photos under each of three suns and relit under the others; the table is light/summary.md.
$(OUT)/light/summary.md:
	$(MAKE) -f pipelines/light-reference.mk BIN=$(BIN) OUT=$(OUT)/light MODELS="paper bounces4"
	@echo "demo: the light model against Cycles in $(OUT)/light/summary.md"
