import sys, time, yaml
from pathlib import Path
import bt_robot.world.scene_io as S
root = Path(sys.argv[1])
for f in sorted(root.glob("scenes/*.yaml")):
    text = f.read_text()
    t = time.perf_counter(); a = S._Doc(f, text); t1 = time.perf_counter()
    orig = S._compose
    S._compose = lambda tx: yaml.compose(tx, Loader=yaml.SafeLoader)
    t2 = time.perf_counter(); b = S._Doc(f, text); t3 = time.perf_counter()
    S._compose = orig
    print(f.name, "same data and lines" if (a.data, a.lines) == (b.data, b.lines) else "DIFFERENT", f"libyaml {t1-t:.4f} s, PyYAML {t3-t2:.4f} s")
