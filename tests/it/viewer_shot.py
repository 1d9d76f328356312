"""Screenshots of a drillsim recording in the real Rerun viewer, headless.

Usage: python viewer_shot.py RECORDING.rrd OUT_DIR PORT TIMEOUT_S PALETTE_JSON

Reads the recording's blueprint (its views: id, title, whether an eye is
set), spawns the viewer of the pinned rerun-sdk wheel headless on PORT, logs
the recording into it, and saves a screenshot of the whole viewer
(OUT_DIR/viewer.png) and of every 3-D and 2-D view (OUT_DIR/view-N.png), each once the
picture has stopped changing. Then finds in each view's picture the pixels
of each colour of PALETTE_JSON ({"name": [r, g, b]}): pixels whose colour
minus its grey level points the colour's way (lighting scales it, a hue
survives) with at least 40 % of its strength.

Prints JSON on stdout: {"viewer": PATH, "views": [{"id", "title", "class",
"eye", "png", "size": [w, h], "spread": largest channel standard deviation,
"colours": {name: {"count", "box": [x0, x1, y0, y1] as fractions of the
view's width and height, "centre": [x, y] (fractions), "ring": [median distance from the centre as
a fraction of the view's smaller side, share of the pixels within 15 % of
that distance, how many of 8 sectors around the centre hold pixels]}}}]}. Exits non-zero saying why when
the viewer does not start, does not listen or gives no picture in time.

The viewer's own stderr goes to OUT_DIR/viewer-stderr.log, read while
waiting: a viewer that says it has no graphics ("Failed to get render
context", "No graphics adapter") fails the script at once with the fix,
instead of after TIMEOUT_S.
"""
import json, os, socket, sys, time

import numpy as np
from PIL import Image
import rerun as rr
from rerun.experimental import RrdReader, ViewerClient

rrd, out, port = sys.argv[1], os.path.abspath(sys.argv[2]), int(sys.argv[3])
timeout = float(sys.argv[4])
palette = json.loads(sys.argv[5])
deadline = time.monotonic() + timeout


FIX = "apt-get install -y mesa-vulkan-drivers (as root: Mesa's software Vulkan driver, lavapipe)"
# What the viewer prints when it cannot render.
NO_GRAPHICS = ("Failed to get render context", "No graphics adapter", "no suitable adapter")
log_path = None


def viewer_log():
    try:
        with open(log_path, errors="replace") as f:
            return f.read()
    except (OSError, TypeError):
        return ""


def fail(why):
    log = viewer_log()
    tail = "\n".join(log.splitlines()[-30:])
    print(f"viewer_shot: {why}" + (f"\nthe viewer's stderr ({log_path}), last lines:\n{tail}" if tail else ""),
          file=sys.stderr)
    sys.exit(2)


def check_viewer():
    """Fails at once when the viewer has said it cannot render."""
    log = viewer_log()
    for marker in NO_GRAPHICS:
        if marker in log:
            fail(f"the viewer cannot render ({marker!r}): no usable Vulkan driver; fix: {FIX}")


def views_of(path):
    reader = RrdReader(path)
    bps = reader.blueprints()
    if len(bps) != 1:
        fail(f"{path} holds {len(bps)} blueprints, expected 1")
    table = reader.stream(store=bps[0]).collect().reader(
        index="blueprint", contents="/view/**").to_arrow_table()
    views = {}
    for name in table.column_names:
        if not name.startswith("/view/"):
            continue
        entity, _, component = name.partition(":")
        vid = entity.split("/")[2]
        v = views.setdefault(vid, {"id": vid, "title": None, "class": None, "eye": False})
        values = [x for x in table.column(name).to_pylist() if x is not None]
        first = values[0][0] if values and isinstance(values[0], list) else (values[0] if values else None)
        if component == "ViewBlueprint:display_name":
            v["title"] = first
        elif component == "ViewBlueprint:class_identifier":
            v["class"] = first
        elif entity.endswith("/EyeControls3D") and component == "EyeControls3D:position":
            v["eye"] = True
    # The spatial views (plots in tabs out of sight give no picture).
    return [v for v in views.values() if v["class"] in ("3D", "2D")]


def wait_listening():
    while time.monotonic() < deadline:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=1).close()
            return
        except OSError:
            check_viewer()
            time.sleep(0.2)
    fail(f"the viewer does not listen on port {port} after {timeout:.0f} s "
         f"(no Vulkan driver? {FIX})")


def shot(client, path, view_id=None):
    """A screenshot taken again until two in a row are equal (loaded, drawn)."""
    prev = None
    k = 0
    while time.monotonic() < deadline:
        check_viewer()
        tmp = f"{path}.{k}.png"
        k += 1
        try:
            client.save_screenshot(tmp, view_id)
        except Exception as e:  # the viewer may still be starting up
            last = e
            time.sleep(0.5)
            continue
        while not os.path.exists(tmp) and time.monotonic() < deadline:
            time.sleep(0.1)
        time.sleep(0.2)  # the file is written in one go; let it close
        try:
            img = np.asarray(Image.open(tmp).convert("RGB"))
        except Exception as e:
            last = e
            time.sleep(0.5)
            continue
        os.remove(tmp)
        if prev is not None and prev.shape == img.shape and np.array_equal(prev, img) \
                and img.reshape(-1, 3).std(axis=0).max() > 1.0:
            Image.fromarray(img).save(path, optimize=True)
            return
        prev = img
        time.sleep(1.0)
    fail(f"no steady screenshot {path} after {timeout:.0f} s")


def colours(path):
    img = np.asarray(Image.open(path).convert("RGB")).astype(float)
    h, w, _ = img.shape
    chroma = img - img.mean(axis=-1, keepdims=True)
    norm = np.linalg.norm(chroma, axis=-1)
    found = {}
    for name, rgb in palette.items():
        p = np.array(rgb, dtype=float)
        pc = p - p.mean()
        pn = np.linalg.norm(pc)
        cos = (chroma @ pc) / (norm * pn + 1e-9)
        ys, xs = np.nonzero((cos > 0.95) & (norm > 0.4 * pn))
        if len(xs) == 0:
            found[name] = {"count": 0}
            continue
        cx, cy = xs.mean(), ys.mean()
        r = np.hypot(xs - cx, ys - cy)
        rm = float(np.median(r))
        sectors = np.floor((np.arctan2(ys - cy, xs - cx) + np.pi) / (np.pi / 4)).astype(int) % 8
        found[name] = {
            "count": int(len(xs)),
            "box": [xs.min() / w, (xs.max() + 1) / w, ys.min() / h, (ys.max() + 1) / h],
            "centre": [cx / w, cy / h],
            "ring": [rm / min(w, h), float(np.mean(np.abs(r - rm) < 0.15 * rm)), int(len(set(sectors.tolist())))],
        }
    return {"size": [w, h], "spread": float(img.reshape(-1, 3).std(axis=0).max()), "colours": found}


views = views_of(rrd)
os.makedirs(out, exist_ok=True)
log_path = os.path.join(out, "viewer-stderr.log")
# The viewer inherits fd 2: point it at the log while spawning.
saved = os.dup(2)
spawn_error = None
with open(log_path, "wb") as log:
    os.dup2(log.fileno(), 2)
    try:
        client = ViewerClient.spawn(headless=True, port=port, hide_welcome_screen=True)
    except Exception as e:
        spawn_error = e
    finally:
        os.dup2(saved, 2)
        os.close(saved)
if spawn_error is not None:
    fail(f"cannot spawn the Rerun viewer ({spawn_error}); is the wheel's `rerun` on PATH?")
try:
    wait_listening()
    rr.init("drillsim-shot", spawn=False)
    rr.connect_grpc(f"rerun+http://127.0.0.1:{port}/proxy")
    rr.log_file_from_path(rrd)
    rr.flush() if hasattr(rr, "flush") else None
    shot(client, os.path.join(out, "viewer.png"))
    for i, v in enumerate(views):
        v["png"] = os.path.join(out, f"view-{i}.png")
        shot(client, v["png"], v["id"])
finally:
    client.close()
for v in views:
    v.update(colours(v["png"]))
print(json.dumps({"views": views, "viewer": os.path.join(out, "viewer.png")}))
