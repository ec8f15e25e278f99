// Draws a frame's scene (the environment's 2-D primitives, src/gairl/envs/scene.h, or a Python
// environment's render() picture) on a canvas: the view box is fitted into the canvas with its
// aspect ratio kept, y pointing up. Also the
// page's number formats for people (GairlFormat): "—" for what is absent, rounded figures,
// durations as m:ss, log lines with their JSON objects and long decimals made readable.
'use strict';

(function (global) {
  function css(c) {
    if (!c) return 'rgba(0,0,0,0)';
    const f = (v) => Math.round(Math.max(0, Math.min(1, v)) * 255);
    return `rgba(${f(c[0])},${f(c[1])},${f(c[2])},${c.length > 3 ? c[3] : 1})`;
  }
  const visible = (c) => c && (c.length < 4 || c[3] > 0);

  // Returns the world → pixel transform used, so callers (tests) can check it.
  function drawScene(ctx, scene, width, height) {
    const [xmin, xmax, ymin, ymax] = scene.view;
    const s = Math.min(width / (xmax - xmin), height / (ymax - ymin));
    const ox = (width - (xmax - xmin) * s) / 2, oy = (height - (ymax - ymin) * s) / 2;
    const X = (x) => ox + (x - xmin) * s;
    const Y = (y) => oy + (ymax - y) * s;
    ctx.save();
    ctx.fillStyle = '#e9ecf0';
    ctx.fillRect(0, 0, width, height);
    ctx.fillStyle = css(scene.background);
    ctx.fillRect(ox, oy, (xmax - xmin) * s, (ymax - ymin) * s);
    ctx.beginPath();
    ctx.rect(ox, oy, (xmax - xmin) * s, (ymax - ymin) * s);
    ctx.clip();
    // A render() frame (scene.image, decoded by decodeImage): stretched over the view box.
    if (scene.image && scene.image.bitmap) {
      ctx.imageSmoothingEnabled = false;
      ctx.drawImage(scene.image.bitmap, ox, oy, (xmax - xmin) * s, (ymax - ymin) * s);
    }
    ctx.lineJoin = 'round';
    for (const sh of scene.shapes) {
      const pts = sh.points || [];
      const lw = Math.max(1, (sh.width || 0) * s);
      switch (sh.kind) {
        case 'polygon': {
          if (pts.length < 2) break;
          ctx.beginPath();
          ctx.moveTo(X(pts[0][0]), Y(pts[0][1]));
          for (let i = 1; i < pts.length; i++) ctx.lineTo(X(pts[i][0]), Y(pts[i][1]));
          ctx.closePath();
          if (visible(sh.fill)) { ctx.fillStyle = css(sh.fill); ctx.fill(); }
          if (visible(sh.stroke)) { ctx.strokeStyle = css(sh.stroke); ctx.lineWidth = lw; ctx.stroke(); }
          break;
        }
        case 'capsule': {
          if (pts.length < 2) break;
          ctx.lineCap = 'round';
          const r = Math.max(1, sh.radius * s);
          ctx.beginPath();
          ctx.moveTo(X(pts[0][0]), Y(pts[0][1]));
          ctx.lineTo(X(pts[1][0]), Y(pts[1][1]));
          if (visible(sh.stroke)) { ctx.strokeStyle = css(sh.stroke); ctx.lineWidth = 2 * r + 2 * lw; ctx.stroke(); }
          ctx.strokeStyle = css(sh.fill);
          ctx.lineWidth = 2 * r;
          ctx.stroke();
          break;
        }
        case 'circle': {
          if (pts.length < 1) break;
          ctx.beginPath();
          ctx.arc(X(pts[0][0]), Y(pts[0][1]), Math.max(1, sh.radius * s), 0, 2 * Math.PI);
          if (visible(sh.fill)) { ctx.fillStyle = css(sh.fill); ctx.fill(); }
          if (visible(sh.stroke)) { ctx.strokeStyle = css(sh.stroke); ctx.lineWidth = lw; ctx.stroke(); }
          break;
        }
        case 'line': {
          if (pts.length < 2) break;
          ctx.lineCap = 'round';
          ctx.beginPath();
          ctx.moveTo(X(pts[0][0]), Y(pts[0][1]));
          for (let i = 1; i < pts.length; i++) ctx.lineTo(X(pts[i][0]), Y(pts[i][1]));
          ctx.strokeStyle = css(visible(sh.stroke) ? sh.stroke : sh.fill);
          ctx.lineWidth = lw;
          ctx.stroke();
          break;
        }
        default:
          break;  // a primitive this page does not know is skipped, not fatal
      }
    }
    ctx.restore();
    return { scale: s, ox, oy };
  }

  // A scene's picture ({width, height, png: base64}, src/gairl/envs/scene_image.h) decoded into
  // scene.image.bitmap; resolves at once for a scene without one.
  function decodeImage(scene) {
    const im = scene && scene.image;
    if (!im || im.bitmap) return Promise.resolve(scene);
    const bytes = Uint8Array.from(atob(im.png), (c) => c.charCodeAt(0));
    return createImageBitmap(new Blob([bytes], { type: 'image/png' })).then((b) => { im.bitmap = b; return scene; });
  }

  global.GairlScene = { drawScene, css, decodeImage };

  const absent = (v) => v === null || v === undefined || (typeof v === 'number' && !Number.isFinite(v));
  // A figure to `digits` decimals with thousands separators; "—" when absent.
  function num(v, digits = 0) {
    if (absent(v)) return '—';
    return Number(v).toLocaleString('en-US', { minimumFractionDigits: digits, maximumFractionDigits: digits });
  }
  // A figure with about three significant digits (losses, rewards), e.g. 0.0123, 1.23, 123.
  function sig(v) {
    if (absent(v)) return '—';
    const a = Math.abs(v);
    return num(v, a >= 100 || a === 0 ? 0 : a >= 10 ? 1 : a >= 1 ? 2 : Math.min(4, 2 - Math.floor(Math.log10(a))));
  }
  function signed(v) { return absent(v) ? '—' : (v > 0 ? '+' : v < 0 ? '−' : '') + sig(Math.abs(v)); }
  function percent(share) { return absent(share) ? '—' : Math.round(100 * share) + ' %'; }
  // Seconds as m:ss (h:mm:ss from an hour on).
  function duration(s) {
    if (absent(s)) return '—';
    const t = Math.max(0, Math.round(s)), h = Math.floor(t / 3600), m = Math.floor((t % 3600) / 60), x = t % 60;
    const two = (v) => String(v).padStart(2, '0');
    return h ? `${h}:${two(m)}:${two(x)}` : `${m}:${two(x)}`;
  }
  // A JSON value as words: {"expert":0.4912,"generator":0.13} → "expert 0.491, generator 0.13".
  function words(v) {
    if (typeof v === 'number') return sig(v);
    if (Array.isArray(v)) return v.map(words).join(', ');
    if (v && typeof v === 'object') return Object.entries(v).map(([k, x]) => `${k.replace(/_/g, ' ')} ${words(x)}`).join(', ');
    return String(v);
  }
  // A log line for people: a line that is JSON, or holds flat JSON objects, is put in words, and
  // decimals longer than three places are rounded.
  function logLine(line) {
    let s = String(line);
    try { const j = JSON.parse(s); if (j && typeof j === 'object') return words(j); } catch { /* not JSON */ }
    s = s.replace(/\{[^{}]*\}/g, (m) => { try { return words(JSON.parse(m)); } catch { return m; } });
    return s.replace(/-?\d+\.\d{4,}(e[+-]?\d+)?/gi, (m) => sig(Number(m)));
  }
  global.GairlFormat = { absent, num, sig, signed, percent, duration, logLine };
})(window);
