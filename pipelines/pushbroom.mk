# Sensors that do not exist yet over Giza (seed §2.2, §4.1). Needs the Giza pipeline's registered views and mesh:
# make -f pipelines/giza.mk first (same OUT).
#  - img2's camera as a physical pushbroom: a detector line on an orbit with its pointing, focal length, line
#    period and attitude rates fitted to img2's RPC (umbra-fit-sensor); img2 rendered through it from img1 alone
#    and compared with the real img2; then the same sensor with jitter, a yaw drift, butted arrays and detector
#    offsets, with the displacement truth against the ideal one.
#  - a Pleiades-like line looking 10 degrees backward (samples/sensors/), ideal and with errors.
# Every simulated image is a float GeoTIFF carrying an RPC fitted to its exact model (gdalinfo shows it).
include $(dir $(lastword $(MAKEFILE_LIST)))common.mk

BIN ?= build
OUT ?= giza-out
SENSORS ?= samples/sensors/giza-pushbroom.jsonl
ALTITUDE ?= 700000
HEIGHTS ?= 40 250
P := $(OUT)/pushbroom
RENDER := $(BIN)/tools/umbra-render --views $(OUT)/registered.jsonl --mesh $(OUT)/pyramid.ply --frame $(OUT)/frame.json \
  --only img1.tif -k 2
comma := ,

.PHONY: all
all: $(P)/img2-physical-from-img1.json $(P)/img2-physical-errors.json $(P)/backward.json $(P)/backward-errors.json \
     $(P)/img2-physical-fit.json

$(P)/img2-physical.jsonl $(P)/img2-physical-fit.json &: $(OUT)/registered.jsonl $(OUT)/frame.json
	mkdir -p $(P)
	$(BIN)/tools/umbra-fit-sensor --views $(OUT)/registered.jsonl --view img2.tif --frame $(OUT)/frame.json \
	  --heights $(HEIGHTS) --altitude $(ALTITUDE) --name img2-physical -o $(P)/img2-physical.jsonl --report $(P)/img2-physical-fit.json

$(P)/img2-physical-from-img1.json: $(P)/img2-physical.jsonl
	$(RENDER) --new $< -o $(P)/img2-physical-from-img1.tif --compare img2.tif --truth source,mask --previews > $@.tmp
	mv $@.tmp $@

# The fitted sensor with the errors of seed §4.1 (pipelines/sensor-errors.jq).
$(P)/img2-physical-errors.jsonl: $(P)/img2-physical.jsonl pipelines/sensor-errors.jq
	jq -c -f pipelines/sensor-errors.jq $< > $@.tmp
	mv $@.tmp $@

$(P)/img2-physical-errors.json: $(P)/img2-physical-errors.jsonl
	$(RENDER) --new $< -o $(P)/img2-physical-errors.tif --compare img2.tif --truth source,mask,displacement --previews > $@.tmp
	mv $@.tmp $@

$(P)/%.json: $(OUT)/registered.jsonl $(OUT)/pyramid.ply $(SENSORS)
	mkdir -p $(P)
	$(RENDER) --new $(SENSORS) --new-view $* -o $(P)/$*.tif --truth depth,ground,mask$(if $(findstring errors,$*),$(comma)displacement) \
	  --previews > $@.tmp
	mv $@.tmp $@
