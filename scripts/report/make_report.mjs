#!/usr/bin/env node
// SPDX-License-Identifier: GPL-3.0-or-later
// The static HTML report of a result folder (make -f Makefile.pipeline report / demo / paper).
//
//   node scripts/report/make_report.mjs RESULTS_DIR REPORT_DIR [--max-glb-mb MB] [--expect LIST]
//
// Reads what the Makefile.pipeline recipes leave in RESULTS_DIR (any depth): the stage summaries
// (*.json), the convergence histories of angles-flatten --log (*.flatten.csv), frames.tsv, the
// result meshes (Medit .mesh, parsed here for the dihedral-angle histograms and the boundary
// move) and their .glb views. Writes REPORT_DIR/index.html, the plots as SVG files, viewer.js
// (viewer.js of this folder with three.js, bundled by esbuild into one IIFE script) and
// glb/ID.js per view (the .glb as base64), so that index.html opens from disk with no server;
// a .glb over --max-glb-mb (16) is linked instead of embedded.
// Nothing is written unless everything was read: the report is built in REPORT_DIR.tmp.<pid>
// and renamed at the end. Exit 1 with one line naming the file on bad input.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import * as esbuild from 'esbuild';

const here = path.dirname(fileURLToPath(import.meta.url));
const DEG = 180 / Math.PI;

class ReportError extends Error {}
const fail = (file, what) => { throw new ReportError(`${file}: ${what}`); };

// ---------------------------------------------------------------- reading
function walk(dir, out = []) {
  for (const e of fs.readdirSync(dir, { withFileTypes: true })) {
    const p = path.join(dir, e.name);
    if (e.isDirectory()) {
      if (e.name === 'report' || e.name === 'node_modules' || e.name.includes('.tmp.')) continue;
      walk(p, out);
    } else out.push(p);
  }
  return out;
}

function read_json(file) {
  let text;
  try { text = fs.readFileSync(file, 'utf8'); } catch (e) { fail(file, `cannot read (${e.code})`); }
  try { return JSON.parse(text); } catch (e) { fail(file, `not JSON (${e.message})`); }
}
const maybe_json = (file) => (fs.existsSync(file) ? read_json(file) : null);

function read_table(file, sep) {
  const lines = fs.readFileSync(file, 'utf8').split('\n').filter((l) => l.trim() !== '');
  if (lines.length === 0) fail(file, 'empty table');
  const head = lines[0].split(sep).map((s) => s.trim());
  return lines.slice(1).map((l, i) => {
    const cells = l.split(sep);
    if (cells.length !== head.length) fail(file, `line ${i + 2}: ${cells.length} columns, the header has ${head.length}`);
    const row = {};
    head.forEach((h, k) => { const v = cells[k].trim(); row[h] = v !== '' && !/^0\d/.test(v) && !Number.isNaN(Number(v)) ? Number(v) : v; });
    return row;
  });
}

// Medit .mesh: Vertices and Tetrahedra (what every tool here writes).
function read_medit(file) {
  const text = fs.readFileSync(file, 'utf8');
  const tok = text.split(/\s+/).filter((s) => s.length > 0);
  let i = 0, V = null, T = null;
  const count = (what) => {
    const n = Number(tok[i++]);
    if (!Number.isInteger(n) || n < 0) fail(file, `bad ${what} count`);
    return n;
  };
  while (i < tok.length) {
    const key = tok[i++];
    if (key === 'Vertices') {
      const n = count('vertex');
      V = new Float64Array(3 * n);
      for (let v = 0; v < n; ++v, i += 4) for (let c = 0; c < 3; ++c) V[3 * v + c] = Number(tok[i + c]);
    } else if (key === 'Tetrahedra') {
      const n = count('tet');
      T = new Int32Array(4 * n);
      for (let t = 0; t < n; ++t, i += 5) for (let c = 0; c < 4; ++c) T[4 * t + c] = Number(tok[i + c]) - 1;
    } else if (key === 'Triangles' || key === 'Edges' || key === 'Corners' || key === 'Ridges') {
      const n = count(key);
      i += n * ({ Triangles: 4, Edges: 3, Corners: 1, Ridges: 1 })[key];
    } else if (key === 'End') break;
  }
  if (!V || !T) fail(file, 'no Vertices or no Tetrahedra');
  if (V.some((x) => !Number.isFinite(x))) fail(file, 'non-finite coordinate');
  const nv = V.length / 3;
  if (T.some((x) => !(x >= 0 && x < nv))) fail(file, 'tet vertex out of range');
  return { V, T, nv, nt: T.length / 4 };
}

const sub = (V, a, b) => [V[3 * a] - V[3 * b], V[3 * a + 1] - V[3 * b + 1], V[3 * a + 2] - V[3 * b + 2]];
const cross = (u, v) => [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
const dot = (u, v) => u[0] * v[0] + u[1] * v[1] + u[2] * v[2];

// Per-tet dihedral angles (degrees, geometric, in [0, 180]) and signed volumes.
const EDGES = [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]];
function quality(mesh) {
  const { V, T, nt } = mesh;
  const angles = new Float64Array(6 * nt), min_per_tet = new Float64Array(nt);
  let inverted = 0, lo = Infinity, hi = -Infinity;
  for (let t = 0; t < nt; ++t) {
    const p = [T[4 * t], T[4 * t + 1], T[4 * t + 2], T[4 * t + 3]];
    const vol = dot(cross(sub(V, p[1], p[0]), sub(V, p[2], p[0])), sub(V, p[3], p[0])) / 6;
    if (vol <= 0) ++inverted;
    // Normal of the face opposite vertex k, pointing away from k.
    const normal = (k) => {
      const f = [0, 1, 2, 3].filter((x) => x !== k);
      let n = cross(sub(V, p[f[1]], p[f[0]]), sub(V, p[f[2]], p[f[0]]));
      if (dot(n, sub(V, p[k], p[f[0]])) > 0) n = [-n[0], -n[1], -n[2]];
      return n;
    };
    const N = [0, 1, 2, 3].map(normal);
    let m = Infinity;
    EDGES.forEach(([i, j], e) => {
      const [k, l] = [0, 1, 2, 3].filter((x) => x !== i && x !== j);  // faces sharing edge ij
      const c = dot(N[k], N[l]) / Math.sqrt(dot(N[k], N[k]) * dot(N[l], N[l]));
      const a = Number.isFinite(c) ? 180 - Math.acos(Math.max(-1, Math.min(1, c))) * DEG : 0;
      angles[6 * t + e] = a;
      m = Math.min(m, a);
      lo = Math.min(lo, a);
      hi = Math.max(hi, a);
    });
    min_per_tet[t] = m;
  }
  return { angles, min_per_tet, inverted, min: lo, max: hi };
}

function boundary_vertices(mesh) {
  const faces = new Map();
  const { T, nt } = mesh;
  for (let t = 0; t < nt; ++t)
    for (let k = 0; k < 4; ++k) {
      const f = [0, 1, 2, 3].filter((x) => x !== k).map((x) => T[4 * t + x]).sort((a, b) => a - b).join(',');
      faces.set(f, (faces.get(f) || 0) + 1);
    }
  const out = new Set();
  for (const [f, n] of faces) if (n === 1) for (const v of f.split(',')) out.add(Number(v));
  return out;
}

function diagonal(mesh) {
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (let v = 0; v < mesh.nv; ++v)
    for (let c = 0; c < 3; ++c) { lo[c] = Math.min(lo[c], mesh.V[3 * v + c]); hi[c] = Math.max(hi[c], mesh.V[3 * v + c]); }
  return Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
}

// Largest move of a boundary vertex between two meshes with the same vertices, over the diagonal.
function boundary_move(before, after, file) {
  if (before.nv !== after.nv) fail(file, `${after.nv} vertices, its input has ${before.nv}`);
  let m = 0;
  for (const v of boundary_vertices(before))
    m = Math.max(m, Math.hypot(...[0, 1, 2].map((c) => after.V[3 * v + c] - before.V[3 * v + c])));
  return m / diagonal(before);
}

// ---------------------------------------------------------------- SVG plots
const esc = (s) => String(s).replace(/&/g, '&amp;').replace(/</g, '&lt;').replace(/>/g, '&gt;').replace(/"/g, '&quot;');
const PALETTE = ['#1f77b4', '#d62728', '#2ca02c', '#ff7f0e', '#9467bd', '#8c564b', '#e377c2', '#17becf', '#7f7f7f', '#bcbd22'];

function nice_ticks(lo, hi, log) {
  if (log) {
    const out = [];
    const e0 = Math.floor(Math.log10(lo)), e1 = Math.ceil(Math.log10(hi)), every = Math.max(1, Math.ceil((e1 - e0) / 7));
    for (let e = e0; e <= e1; e += every) out.push(10 ** e);
    return out.filter((t) => t >= lo * 0.999 && t <= hi * 1.001);
  }
  const span = hi - lo || 1, step0 = span / 5, mag = 10 ** Math.floor(Math.log10(step0));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => span / s <= 6);
  const out = [];
  for (let t = Math.ceil(lo / step) * step; t <= hi + step * 1e-9; t += step) out.push(Number(t.toPrecision(12)));
  return out;
}
const fmt_tick = (t, log) => (log ? `1e${Math.round(Math.log10(t))}` : Math.abs(t) >= 1e4 || (t !== 0 && Math.abs(t) < 1e-2) ? t.toExponential(0) : String(t));

// series: [{name, points: [[x, y], ...], mode: 'line'|'points'|'bars', colour?}]; a bar's point is [x, height, width].
function plot({ title, xlabel, ylabel, series, xlog = false, ylog = false, width = 580, height = 300 }) {
  const L = 64, R = 190, Tp = 28, B = 44, W = width - L - R, H = height - Tp - B;
  const pts = series.flatMap((s) => s.points).filter(([x, y]) => Number.isFinite(x) && Number.isFinite(y) && (!xlog || x > 0) && (!ylog || y > 0));
  let svg = `<svg xmlns="http://www.w3.org/2000/svg" width="${width}" height="${height}" viewBox="0 0 ${width} ${height}" font-family="sans-serif" font-size="11">`;
  svg += `<rect width="${width}" height="${height}" fill="white"/><text x="${L + W / 2}" y="16" text-anchor="middle" font-size="13">${esc(title)}</text>`;
  if (pts.length === 0) return svg + `<text x="${L + W / 2}" y="${Tp + H / 2}" text-anchor="middle">no data</text></svg>`;
  let [x0, x1] = [Math.min(...pts.map((p) => p[0])), Math.max(...pts.map((p) => p[0]))];
  let [y0, y1] = [Math.min(...pts.map((p) => p[1])), Math.max(...pts.map((p) => p[1]))];
  if (series.some((s) => s.mode === 'bars') && !ylog) y0 = Math.min(0, y0);
  if (xlog) { x0 = 10 ** Math.floor(Math.log10(x0)); x1 = 10 ** Math.ceil(Math.log10(x1)); } else if (x0 === x1) { x0 -= 1; x1 += 1; }
  if (ylog) { y0 = 10 ** Math.floor(Math.log10(y0)); y1 = 10 ** Math.ceil(Math.log10(y1)); if (y0 === y1) y1 *= 10; } else if (y0 === y1) { y0 -= 1; y1 += 1; }
  const fx = (x) => L + (xlog ? (Math.log10(x) - Math.log10(x0)) / (Math.log10(x1) - Math.log10(x0)) : (x - x0) / (x1 - x0)) * W;
  const fy = (y) => Tp + H - (ylog ? (Math.log10(y) - Math.log10(y0)) / (Math.log10(y1) - Math.log10(y0)) : (y - y0) / (y1 - y0)) * H;
  svg += `<g stroke="#ddd">`;
  for (const t of nice_ticks(x0, x1, xlog)) svg += `<line x1="${fx(t)}" x2="${fx(t)}" y1="${Tp}" y2="${Tp + H}"/>`;
  for (const t of nice_ticks(y0, y1, ylog)) svg += `<line x1="${L}" x2="${L + W}" y1="${fy(t)}" y2="${fy(t)}"/>`;
  svg += `</g><rect x="${L}" y="${Tp}" width="${W}" height="${H}" fill="none" stroke="#333"/>`;
  for (const t of nice_ticks(x0, x1, xlog)) svg += `<text x="${fx(t)}" y="${Tp + H + 14}" text-anchor="middle">${fmt_tick(t, xlog)}</text>`;
  for (const t of nice_ticks(y0, y1, ylog)) svg += `<text x="${L - 4}" y="${fy(t) + 4}" text-anchor="end">${fmt_tick(t, ylog)}</text>`;
  svg += `<text x="${L + W / 2}" y="${height - 8}" text-anchor="middle">${esc(xlabel)}</text>`;
  svg += `<text transform="translate(14 ${Tp + H / 2}) rotate(-90)" text-anchor="middle">${esc(ylabel)}</text>`;
  svg += `<clipPath id="c"><rect x="${L}" y="${Tp}" width="${W}" height="${H}"/></clipPath><g clip-path="url(#c)">`;
  series.forEach((s, k) => {
    const col = s.colour || PALETTE[k % PALETTE.length];
    const p = s.points.filter(([x, y]) => Number.isFinite(x) && Number.isFinite(y) && (!xlog || x > 0) && (!ylog || y > 0));
    if (s.mode === 'bars') {
      for (const [x, y, w] of p) svg += `<rect x="${fx(x)}" y="${fy(y)}" width="${Math.max(1, fx(x + w) - fx(x) - 1)}" height="${fy(ylog ? y0 : 0) - fy(y)}" fill="${col}" fill-opacity="0.8"/>`;
    } else {
      if (s.mode !== 'points' && p.length > 1) svg += `<polyline fill="none" stroke="${col}" stroke-width="1.6" points="${p.map(([x, y]) => `${fx(x).toFixed(1)},${fy(y).toFixed(1)}`).join(' ')}"/>`;
      if (s.mode !== 'line' || p.length === 1) for (const [x, y] of p) svg += `<circle cx="${fx(x).toFixed(1)}" cy="${fy(y).toFixed(1)}" r="3" fill="${col}"/>`;
    }
  });
  svg += `</g>`;
  series.slice(0, 14).forEach((s, k) => {
    const col = s.colour || PALETTE[k % PALETTE.length];
    svg += `<rect x="${L + W + 10}" y="${Tp + 4 + 15 * k}" width="10" height="10" fill="${col}"/><text x="${L + W + 24}" y="${Tp + 13 + 15 * k}">${esc(s.name.length > 28 ? s.name.slice(0, 27) + '…' : s.name)}</text>`;
  });
  if (series.length > 14) svg += `<text x="${L + W + 10}" y="${Tp + 13 + 15 * 14}">+${series.length - 14} more</text>`;
  return svg + `</svg>`;
}

function histogram(values, lo, hi, bins) {
  const counts = new Array(bins).fill(0), w = (hi - lo) / bins;
  for (const v of values) counts[Math.min(bins - 1, Math.max(0, Math.floor((v - lo) / w)))]++;
  return counts.map((c, i) => [lo + i * w, c / values.length, w]);
}

// ---------------------------------------------------------------- collecting results
const g = (o, ...keys) => { for (const k of keys) { if (o == null) return undefined; o = o[k]; } return o; };
const num = (x, digits = 3) => (typeof x === 'number' && Number.isFinite(x) ? (Math.abs(x) !== 0 && (Math.abs(x) < 1e-3 || Math.abs(x) >= 1e5) ? x.toExponential(2) : Number(x.toFixed(digits)).toString()) : x == null || typeof x === 'number' ? '–' : esc(x));

let max_glb_bytes = 16e6, expected = [];
const skipped_views = [];
function main(argv) {
  const k = argv.indexOf('--max-glb-mb');
  if (k >= 0) {
    max_glb_bytes = Number(argv[k + 1]) * 1e6;
    if (!(max_glb_bytes >= 0)) { console.error('make_report: error: --max-glb-mb needs a number of megabytes'); return 2; }
    argv.splice(k, 2);
  }
  const x = argv.indexOf('--expect');
  if (x >= 0) {
    const list = argv[x + 1];
    if (!list || !fs.existsSync(list)) fail(list || '--expect', 'no such file');
    expected = fs.readFileSync(list, 'utf8').split('\n').filter((l) => l.trim() !== '');
    argv.splice(x, 2);
  }
  if (argv.length !== 2) { console.error('usage: make_report.mjs RESULTS_DIR REPORT_DIR [--max-glb-mb MB] [--expect LIST]'); return 2; }
  const [from, to] = argv.map((p) => path.resolve(p));
  if (!fs.existsSync(from) || !fs.statSync(from).isDirectory()) fail(from, 'no such result folder');
  const files = walk(from).sort();
  const rel = (p) => path.relative(from, p);
  const stem = (p, suffix) => p.slice(0, p.length - suffix.length);
  const views = [];  // {id, glb, title, caption}
  const add_view = (glb, title, caption) => {
    if (!fs.existsSync(glb)) return '';
    if (fs.statSync(glb).size > max_glb_bytes) {  // too big to embed: a link to the file instead
      skipped_views.push({ glb, title });
      return '';
    }
    const id = `v${views.length}`;
    views.push({ id, glb, title, caption });
    return id;
  };
  const meshes = new Map();
  const mesh = (p) => { if (!meshes.has(p)) meshes.set(p, read_medit(p)); return meshes.get(p); };
  const qualities = new Map();
  const qual = (p) => { if (!qualities.has(p)) qualities.set(p, quality(mesh(p))); return qualities.get(p); };
  const flatten_runs = [];  // for Table 2, Figure 1 and the timings
  const flatten_run = (app, name, prefix, result_mesh) => {
    const stats = maybe_json(`${prefix}.flatten.json`);
    if (!stats) return null;
    const csv = fs.existsSync(`${prefix}.flatten.csv`) ? read_table(`${prefix}.flatten.csv`, ',') : null;
    const run = { app, name, stats, csv, tets: fs.existsSync(result_mesh) ? mesh(result_mesh).nt : null, a2m: null };
    flatten_runs.push(run);
    return run;
  };
  const sections = [];

  // Round trips.
  {
    const rows = [];
    for (const f of files.filter((p) => p.endsWith('.roundtrip.json'))) {
      const p = stem(f, '.json'), s = read_json(f), name = path.basename(stem(f, '.roundtrip.json'));
      const m = `${p}.mesh`;
      if (!fs.existsSync(m)) continue;
      const run = flatten_run('round trip', name, p, m);
      if (run) run.a2m = s;
      rows.push({ name, dir: rel(path.dirname(f)), tets: mesh(m).nt, q: qual(m), s, run, view: add_view(`${p}.glb`, `${name}: round trip`, 'mesh2angles | angles-flatten | angles2mesh') });
    }
    if (rows.length) sections.push({ id: 'roundtrip', title: 'Round trip (positions → angles → positions)', rows, html: () =>
      table(['mesh', 'tets', 'inverted', 'min / max dihedral (deg)', 'max |flat − recon| angle (deg)', 'aligned rms / diagonal', 'flatten iterations', 'time (s)'],
        rows.map((r) => [r.name, r.tets, r.q.inverted, `${num(r.q.min, 2)} / ${num(r.q.max, 2)}`, num(g(r.s, 'angle_error_deg', 'max')), num(g(r.s, 'compare', 'aligned_rms_relative')),
          num(g(r.run, 'stats', 'iterations')), num((g(r.run, 'stats', 'seconds') || 0) + (g(r.s, 'seconds', 'total') || 0), 2)])) + views_html(rows.map((r) => r.view)) });
  }

  // Connectivity shapes.
  {
    const rows = [];
    for (const f of files.filter((p) => p.endsWith('.shape.json'))) {
      const p = stem(f, '.json'), s = read_json(f), name = path.basename(stem(f, '.shape.json')), m = `${p}.mesh`;
      if (!fs.existsSync(m)) continue;
      const run = flatten_run('connectivity shape', name, p, m);
      if (run) run.a2m = s;
      rows.push({ name, tets: mesh(m).nt, q: qual(m), s, run, view: add_view(`${p}.glb`, `${name}: connectivity shape`, 'positions erased (angles-edit regular), flattened, reconstructed') });
    }
    if (rows.length) sections.push({ id: 'connectivity', title: 'Connectivity shapes (Sec. 5.3)', rows, html: () =>
      table(['mesh', 'tets', 'inverted', 'min / max dihedral (deg)', 'aligned rms / diagonal vs original', 'condition max / mean', 'flatten iterations', 'time (s)'],
        rows.map((r) => [r.name, r.tets, r.q.inverted, `${num(r.q.min, 2)} / ${num(r.q.max, 2)}`, num(g(r.s, 'compare', 'aligned_rms_relative')),
          `${num(g(r.s, 'compare', 'condition', 'max'))} / ${num(g(r.s, 'compare', 'condition', 'mean'))}`, num(g(r.run, 'stats', 'iterations')),
          num((g(r.run, 'stats', 'seconds') || 0) + (g(r.s, 'seconds', 'total') || 0), 2)])) + views_html(rows.map((r) => r.view)) });
  }

  // Untangling / optimization: Table 1 analog.
  {
    const rows = [];
    for (const f of files.filter((p) => p.endsWith('.optimized.mesh.json'))) {
      const m = stem(f, '.json'), before = stem(f, '.optimized.mesh.json') + '.mesh', name = path.basename(stem(f, '.optimized.mesh.json'));
      if (!fs.existsSync(m)) continue;
      const s = read_json(f), run = flatten_run('untangling', name, m, m), m2a = maybe_json(`${m}.m2a.json`);
      if (run) run.a2m = s;
      // Before: the input .mesh when there is one (measured here), else mesh2angles' summary of it.
      const medit = fs.existsSync(before);
      if (!medit && !m2a) continue;
      const qb = medit ? qual(before) : { inverted: g(m2a, 'source', 'inverted_tets'), min: g(m2a, 'source', 'min_dihedral_deg'), max: g(m2a, 'source', 'max_dihedral_deg'), angles: null };
      rows.push({ name, tets: mesh(m).nt, qb, qa: qual(m), move: medit ? boundary_move(mesh(before), mesh(m), m) : null, s, run,
        view: add_view(stem(m, '.mesh') + '.glb', `${name}: optimized`, 'mesh2angles | angles-edit optimize | angles-flatten | angles2mesh') });
    }
    if (rows.length) {
      const hists = rows.filter((r) => r.qb.angles).map((r, k) => {
        const file = `hist_untangle_${k}.svg`;
        return { file, svg: plot({ title: `${r.name}: dihedral angles`, xlabel: 'dihedral angle (deg)', ylabel: 'fraction of angles',
          series: [{ name: 'before', mode: 'bars', colour: '#d62728', points: histogram(r.qb.angles, 0, 180, 36).map(([x, y, w]) => [x, y, w / 2]) },
                   { name: 'after', mode: 'bars', colour: '#1f77b4', points: histogram(r.qa.angles, 0, 180, 36).map(([x, y, w]) => [x + w / 2, y, w / 2]) }] }) };
      });
      sections.push({ id: 'untangle', title: 'Untangling and optimization with a fixed boundary (Sec. 5.4, Table 1 analog)', rows, svgs: hists, html: () =>
        table(['mesh', 'tets', 'inverted before → after', 'min dihedral before → after (deg)', 'max dihedral before → after (deg)', 'boundary move / diagonal', 'flatten iterations', 'time (s)'],
          rows.map((r) => [r.name, r.tets, `${r.qb.inverted} → ${r.qa.inverted}`, `${num(r.qb.min, 2)} → ${num(r.qa.min, 2)}`, `${num(r.qb.max, 2)} → ${num(r.qa.max, 2)}`,
            num(r.move), num(g(r.run, 'stats', 'iterations')), num((g(r.run, 'stats', 'seconds') || 0) + (g(r.s, 'seconds', 'total') || 0), 2)])) +
        `<p class="note">Before: the input mesh (made by <code>mesh-generate tangle</code>, or a tangled benchmark); dihedral angles, inversions and the boundary move are measured by this report from the two .mesh files (for an input in another format, before is mesh2angles' summary and the boundary move is not measured). Time: angles-flatten + angles2mesh.</p>` +
        figures(hists) + views_html(rows.map((r) => r.view)) });
    }
  }

  // Interpolation frames.
  {
    const blocks = [];
    for (const f of files.filter((p) => path.basename(p) === 'frames.tsv')) {
      const dir = path.dirname(f), rows = read_table(f, '\t'), name = rel(dir) || '.';
      if (rows.length === 0) continue;
      const pick = [...new Set([0, Math.floor((rows.length - 1) / 2), rows.length - 1])];
      const ids = pick.map((i) => add_view(path.join(dir, `frame_${rows[i].frame}.glb`), `${name}: frame ${rows[i].frame}`, `frame ${i + 1} of ${rows.length}`));
      const svg = { file: `frames_${blocks.length}.svg`, svg: plot({ title: `${name}: distortion along the frames (Figure 5)`, xlabel: 'frame', ylabel: 'condition number (max, mean)',
        series: [{ name: 'max', points: rows.map((r, i) => [i, r.cond_max]) }, { name: 'mean', points: rows.map((r, i) => [i, r.cond_mean]) }] }) };
      blocks.push({ name, rows, ids, svg });
    }
    if (blocks.length) sections.push({ id: 'interpolation', title: 'Shape interpolation (Sec. 5.2)', svgs: blocks.map((b) => b.svg), html: () => blocks.map((b) =>
      `<h3>${esc(b.name)}</h3>` + table(['frame', 'tets', 'inverted', 'min / max dihedral (deg)', 'volume', 'condition max / mean', 'aligned rms / diagonal vs first pose', 'time (s)'],
        b.rows.map((r) => [r.frame, r.tets, r.inverted, `${num(r.min_dihedral_deg, 2)} / ${num(r.max_dihedral_deg, 2)}`, num(r.volume, 4), `${num(r.cond_max)} / ${num(r.cond_mean)}`, num(r.aligned_rms_rel), num(r.seconds, 2)])) +
      figures([b.svg]) + views_html(b.ids)).join('') });
  }

  // Polycubes.
  {
    const rows = [];
    for (const f of files.filter((p) => p.endsWith('.polycube.summary.json'))) {
      const p = stem(f, '.summary.json'), s = read_json(f), name = path.basename(stem(f, '.polycube.summary.json')), m = `${p}.mesh`;
      if (!fs.existsSync(m)) continue;
      const run = flatten_run('polycube', name, p, m);
      if (run) run.a2m = s['angles2mesh'];
      rows.push({ name, tets: mesh(m).nt, q: qual(m), s, run, view: add_view(`${p}.glb`, `${name}: polycube`, 'mesh2angles | angles-edit polycube | angles-flatten | angles2mesh') });
    }
    if (rows.length) sections.push({ id: 'polycube', title: 'Volume parameterization onto a polycube (Sec. 5.1)', rows, html: () =>
      table(['surface', 'tets', 'patches', 'θ_b (deg)', 'inverted', 'min / max dihedral (deg)', 'normal deviation max / mean (deg)', 'flatten iterations', 'time (s)'],
        rows.map((r) => [r.name, r.tets, num(g(r.s, 'polycube', 'labels', 'patches')), num((g(r.s, 'polycube', 'theta_b') || NaN) * DEG, 2), r.q.inverted, `${num(r.q.min, 2)} / ${num(r.q.max, 2)}`,
          `${num(g(r.s, 'angles2mesh', 'polycube', 'normal_deviation_deg', 'max'))} / ${num(g(r.s, 'angles2mesh', 'polycube', 'normal_deviation_deg', 'mean'))}`,
          num(g(r.run, 'stats', 'iterations')), num((g(r.run, 'stats', 'seconds') || 0) + (g(r.s, 'angles2mesh', 'seconds', 'total') || 0), 2)])) + views_html(rows.map((r) => r.view)) });
  }

  // Compression: rate-distortion.
  {
    const rows = [];
    for (const f of files.filter((p) => /\.q(e|b|p)?\d+\.json$/.test(p) && !p.endsWith('.quantize.json') && !p.endsWith('.flatten.json'))) {
      const p = stem(f, '.json'), m = `${p}.mesh`, qz = maybe_json(`${p}.quantize.json`);
      if (!fs.existsSync(m) || !qz) continue;
      const code = p.slice(p.lastIndexOf('.') + 1), name = path.basename(p.slice(0, p.lastIndexOf('.'))), s = read_json(f);
      const run = flatten_run(`compression ${code}`, `${name}.${code}`, p, m);
      if (run) run.a2m = s;
      rows.push({ name, code, tets: mesh(m).nt, q: qual(m), s, qz, run, view: add_view(`${p}.glb`, `${name} at ${code}`, 'angles-quantize | angles-quantize --decode | angles-flatten | angles2mesh') });
    }
    rows.sort((a, b) => a.name.localeCompare(b.name) || g(a.qz, 'bits_per_vertex', 'total') - g(b.qz, 'bits_per_vertex', 'total'));
    if (rows.length) {
      const by_mesh = [...new Set(rows.map((r) => r.name))];
      const svgs = [
        { file: 'rate_distortion.svg', svg: plot({ title: 'rate-distortion: position error', xlabel: 'bits per vertex (total)', ylabel: 'aligned rms distance / diagonal', ylog: true,
          series: by_mesh.map((n) => ({ name: n, points: rows.filter((r) => r.name === n).map((r) => [g(r.qz, 'bits_per_vertex', 'total'), g(r.s, 'compare', 'aligned_rms_relative')]) })) }) },
        { file: 'rate_angles.svg', svg: plot({ title: 'rate-distortion: angle error', xlabel: 'bits per vertex (total)', ylabel: 'rms angle error (deg)', ylog: true,
          series: by_mesh.map((n) => ({ name: n, points: rows.filter((r) => r.name === n).map((r) => [g(r.qz, 'bits_per_vertex', 'total'), g(r.qz, 'angle_error_deg', 'rms')]) })) }) },
      ];
      sections.push({ id: 'compression', title: 'Compression by quantized angles (Sec. 5.5, rate-distortion)', rows, svgs, html: () =>
        table(['mesh', 'code', 'tets', 'bits/vertex total (geometry + connectivity)', 'quantization rms / max angle error (deg)', 'aligned rms / diagonal', 'inverted', 'min / max dihedral (deg)', 'time (s)'],
          rows.map((r) => [r.name, r.code, r.tets, `${num(g(r.qz, 'bits_per_vertex', 'total'), 1)} (${num(g(r.qz, 'bits_per_vertex', 'geometry'), 1)} + ${num(g(r.qz, 'bits_per_vertex', 'connectivity'), 1)})`,
            `${num(g(r.qz, 'angle_error_deg', 'rms'))} / ${num(g(r.qz, 'angle_error_deg', 'max'))}`, num(g(r.s, 'compare', 'aligned_rms_relative')), r.q.inverted, `${num(r.q.min, 2)} / ${num(r.q.max, 2)}`,
            num((g(r.run, 'stats', 'seconds') || 0) + (g(r.s, 'seconds', 'total') || 0), 2)])) + figures(svgs) + views_html(rows.map((r) => r.view)) });
    }
  }

  // Table 2 analog, Figure 1, timings: every flattening above.
  if (flatten_runs.length) {
    const curves = (key, ylabel, file, title) => ({ file, svg: plot({ title, xlabel: 'iteration (all phases)', ylabel, ylog: true,
      series: flatten_runs.filter((r) => r.csv && r.csv.length).map((r) => ({ name: `${r.app}: ${r.name}`, mode: 'line', points: r.csv.map((c) => [c.total_iterations, c[key]]) })) }) });
    const svgs = [
      curves('distance', 'distance to the input angles', 'convergence_distance.svg', 'Figure 1 analog: objective'),
      curves('max_violation', 'max constraint violation', 'convergence_violation.svg', 'Figure 1 analog: constraints'),
      { file: 'time_vs_tets.svg', svg: plot({ title: 'time against tet count', xlabel: 'tets', ylabel: 'seconds', xlog: true, ylog: true,
        series: [{ name: 'angles-flatten', mode: 'points', points: flatten_runs.map((r) => [r.tets, g(r.stats, 'seconds')]) },
                 { name: 'angles2mesh', mode: 'points', points: flatten_runs.map((r) => [r.tets, g(r.a2m, 'seconds', 'total')]) }] }) },
    ];
    sections.push({ id: 'flattening', title: 'Flattening statistics (Table 2 analog, Figure 1 analog)', svgs, html: () =>
      table(['application', 'mesh', 'tets', 'θ_b (deg)', 'iterations (phases)', 'converged', 'max violation', 'flatten (s)', 'reconstruct (s)'],
        flatten_runs.map((r) => [r.app, r.name, r.tets ?? '–', num(g(r.stats, 'options', 'theta_b') * DEG, 2), `${num(g(r.stats, 'iterations'))} (${num(g(r.stats, 'phases'))})`,
          g(r.stats, 'converged') ? 'yes' : '<b>no</b>', num(Math.max(...Object.values(g(r.stats, 'violations') || {}).filter((x) => typeof x === 'number'))),
          num(g(r.stats, 'seconds'), 2), num(g(r.a2m, 'seconds', 'total'), 2)])) +
      `<p class="note">Curves: angles-flatten <code>--log</code> (one line per run; a jump is the start of a phase).</p>` + figures(svgs) });
  }

  // Runs that did not finish: a flattening summary without its result mesh (e.g. angles-flatten
  // stopped above its tolerance, so the pipe wrote nothing), and the results listed in --expect
  // FILE (one path a line; the paper target writes it) that do not exist.
  {
    const rows = [];
    const result_of = (flat) => {
      const p = stem(flat, '.flatten.json');
      return p.endsWith('.mesh') ? p : `${p}.mesh`;
    };
    for (const f of files.filter((p) => p.endsWith('.flatten.json') && !fs.existsSync(result_of(p)))) {
      const st = read_json(f);
      rows.push([rel(result_of(f)), 'angles-flatten', g(st, 'converged') ? 'converged, a later stage failed' : '<b>not converged</b>',
        num(Math.max(...Object.values(g(st, 'violations') || {}).filter((x) => typeof x === 'number'))), num(g(st, 'iterations')), num(g(st, 'seconds'), 2)]);
    }
    const listed = new Set(rows.map((r) => r[0]));
    for (const e of expected) {
      const p = path.resolve(e);
      if (!fs.existsSync(p) && !listed.has(rel(p))) rows.push([rel(p), 'before angles-flatten', 'no result', '–', '–', '–']);
    }
    if (rows.length) sections.push({ id: 'unfinished', title: 'Runs that did not finish', html: () =>
      table(['result', 'stopped in', 'status', 'max violation', 'iterations', 'seconds'], rows) +
      `<p class="note">The make log names the failing stage and its message; every stage writes its output whole or not at all.</p>` });
  }

  if (sections.length === 0) fail(from, 'no results found (run make -f Makefile.pipeline demo first)');
  return write_report(from, to, sections, views);
}

function table(head, rows) {
  return `<table><thead><tr>${head.map((h) => `<th>${esc(h)}</th>`).join('')}</tr></thead><tbody>` +
    rows.map((r) => `<tr>${r.map((c, i) => `<td${i === 0 ? ' class="name"' : ''}>${typeof c === 'number' ? num(c) : c}</td>`).join('')}</tr>`).join('') + `</tbody></table>`;
}
const figures = (svgs) => `<div class="figures">${svgs.map((s) => `<img src="${s.file}" alt="${esc(s.file)}">`).join('')}</div>`;
let all_views = null;
function views_html(ids) {
  const vs = ids.filter(Boolean).map((id) => all_views.find((v) => v.id === id));
  if (!vs.length) return '';
  return `<div class="views">${vs.map((v) => `<figure><div class="view" data-glb="${v.id}" data-title="${esc(v.title)}"></div><figcaption><b>${esc(v.title)}</b><br>${esc(v.caption)}</figcaption></figure>`).join('')}</div>`;
}

function write_report(from, to, sections, views) {
  all_views = views;
  const tmp = `${to}.tmp.${process.pid}`;
  fs.rmSync(tmp, { recursive: true, force: true });
  fs.mkdirSync(path.join(tmp, 'glb'), { recursive: true });
  try {
    for (const s of sections) for (const svg of s.svgs || []) fs.writeFileSync(path.join(tmp, svg.file), svg.svg);
    for (const v of views) {
      const b64 = fs.readFileSync(v.glb).toString('base64');
      fs.writeFileSync(path.join(tmp, 'glb', `${v.id}.js`), `// ${path.relative(from, v.glb)}\n(window.DIHEDRA_GLB = window.DIHEDRA_GLB || {})[${JSON.stringify(v.id)}] = "${b64}";\n`);
    }
    esbuild.buildSync({ entryPoints: [path.join(here, 'viewer.js')], bundle: true, format: 'iife', minify: true, outfile: path.join(tmp, 'viewer.js'),
      logLevel: 'error', legalComments: 'eof', nodePaths: [path.join(here, 'node_modules')] });
    const body = sections.map((s) => `<section id="${s.id}"><h2>${esc(s.title)}</h2>${s.html()}</section>`).join('\n');
    const html = `<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>dihedra report: ${esc(path.basename(from))}</title>
<style>
body { font-family: sans-serif; margin: 1.5em auto; max-width: 1400px; padding: 0 1em; color: #222; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 13px; }
th, td { border: 1px solid #ccc; padding: 3px 7px; text-align: right; } th { background: #eee; } td.name { text-align: left; }
.figures img { margin: 4px; border: 1px solid #ddd; }
.views { display: flex; flex-wrap: wrap; gap: 10px; } figure { margin: 0; } figcaption { font-size: 12px; max-width: 420px; }
.view { border: 1px solid #bbb; width: 420px; } .view-canvas { display: block; cursor: grab; } .view-controls { font-size: 12px; padding: 2px 4px; background: #fafafa; }
.view-error { color: #b00; font-weight: bold; padding: 1em; } .note { font-size: 12px; color: #555; max-width: 60em; }
.legend span { display: inline-block; width: 14px; height: 14px; vertical-align: middle; margin: 0 3px 0 10px; }
nav a { margin-right: 1em; }
</style></head><body>
<h1>dihedra: results of <code>${esc(path.basename(from))}</code></h1>
<p class="note">Generated by scripts/report/make_report.mjs from ${esc(from)} on ${new Date().toISOString().slice(0, 19).replace('T', ' ')} UTC. Static page: open it from disk, no server needed.
Views: drag to turn, wheel to zoom, right-drag to pan; "cut" clips the mesh along x, y or z (the inside of the shell shows grey).</p>
<p class="legend">Boundary colour = smallest dihedral angle of the tet behind it (angles2mesh --colour-by quality):
<span style="background:#d62628"></span>0°<span style="background:#fccc33"></span>35.3°<span style="background:#2b75cc"></span>≥ 70.5° (regular tet)<span style="background:#ff00ff"></span>inverted or flat</p>
<nav>${sections.map((s) => `<a href="#${s.id}">${esc(s.title.replace(/ \(.*/, ''))}</a>`).join('')}</nav>
${body}
${skipped_views.length ? `<section id="big"><h2>Not embedded</h2><p class="note">Larger than the embedding limit (--max-glb-mb ${max_glb_bytes / 1e6}); open them in any glTF viewer:</p><ul>${skipped_views.map((v) => `<li>${esc(v.title)}: <a href="${esc(pathToFileURL(v.glb).href)}">${esc(path.relative(from, v.glb))}</a></li>`).join('')}</ul></section>` : ''}
${views.map((v) => `<script src="glb/${v.id}.js"></script>`).join('\n')}
<script src="viewer.js"></script>
</body></html>
`;
    fs.writeFileSync(path.join(tmp, 'index.html'), html);
    const screenshots = path.join(to, 'screenshots');
    fs.rmSync(to, { recursive: true, force: true });
    fs.renameSync(tmp, to);
    console.error(`report: ${to}/index.html (${sections.length} sections, ${views.length} views)${fs.existsSync(screenshots) ? '' : ''}`);
  } catch (e) {
    fs.rmSync(tmp, { recursive: true, force: true });
    throw e;
  }
  return 0;
}

try {
  process.exitCode = main(process.argv.slice(2));
} catch (e) {
  if (e instanceof ReportError) { console.error(`make_report: error: ${e.message}`); process.exitCode = 1; } else throw e;
}
