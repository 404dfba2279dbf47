// A client of tether_bridge built on the official Foxglove client library (@foxglove/ws-protocol
// over the `ws` package). Writes what it saw as one JSON object to --out.
//   node bridge_client.js --url ws://127.0.0.1:18229 --out FILE.json --seconds S --mode MODE
// Modes:
//   watch  subscribe to every channel; record each schema (checked to parse), each first message
//          (checked against its schema), counts and rates per topic, /tf's delay (receipt minus the
//          bridge's send stamp) and gaps, pairs of /tf and /joint_states of one state, every
//          /wrench, /status, /operator_force and /ee_reference message.
//   stall  subscribe to every channel, then stop reading the socket for --stall-for seconds after
//          --stall-after seconds (the TCP window fills; the bridge must not queue without bound).
//   bad    the bad clients: malformed JSON, an unknown op, an unknown channel, binary client data,
//          no subprotocol, then --crowd connections at once; each is told why, in its own words.
"use strict";
const fs = require("fs");
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");

const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].slice(2)] = process.argv[i + 1];
const url = args.url;
const seconds = Number(args.seconds ?? 10);
const mode = args.mode ?? "watch";
const decoder = new TextDecoder();
// The wall clock with sub-millisecond resolution (the bridge stamps frames with its wall clock).
const nowNs = () => BigInt(Math.round((performance.timeOrigin + performance.now()) * 1e6));

function fail(message) {
  console.error(`bridge_client (${mode}): ${message}`);
  process.exit(1);
}

// A JSON Schema check of the subset the bridge's schemas use: type, properties, required, items.
function check(schema, value, path) {
  if (Array.isArray(schema.type)) {
    const errors = schema.type.map((type) => check({ ...schema, type }, value, path));
    return errors.includes(null) ? null : errors[0];
  }
  const type = schema.type;
  const ok =
    type === undefined ||
    (type === "null" && value === null) ||
    (type === "object" && value !== null && typeof value === "object" && !Array.isArray(value)) ||
    (type === "array" && Array.isArray(value)) ||
    (type === "string" && typeof value === "string") ||
    (type === "boolean" && typeof value === "boolean") ||
    (type === "number" && typeof value === "number") ||
    (type === "integer" && Number.isInteger(value));
  if (!ok) return `${path}: ${JSON.stringify(value)?.slice(0, 40)} is not of type ${type}`;
  if (type === "object") {
    for (const key of schema.required ?? []) {
      if (!(key in value)) return `${path}: '${key}' is missing`;
    }
    for (const [key, sub] of Object.entries(schema.properties ?? {})) {
      if (key in value) {
        const e = check(sub, value[key], `${path}.${key}`);
        if (e) return e;
      }
    }
  }
  if (type === "array" && schema.items) {
    for (let i = 0; i < value.length; ++i) {
      const e = check(schema.items, value[i], `${path}[${i}]`);
      if (e) return e;
    }
  }
  return null;
}

function connect(subprotocols = [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) {
  const ws = new WebSocket(url, subprotocols);
  return { ws, client: new FoxgloveClient({ ws }) };
}

function watch() {
  const { ws, client } = connect();
  const out = { serverInfo: null, channels: {}, topics: {}, tf: {}, pairs: [], wrench: [], status: [], log: [], statuses: [], operator_force: [], ee_reference: [] };
  const channels = new Map();
  const subscriptions = new Map();
  const tfByTime = new Map();
  const jointsByTime = new Map();
  let tfLast = null;
  const tf = { delays_ms: [], max_delay_ms: 0, max_gap_ms: 0 };
  client.on("serverInfo", (info) => (out.serverInfo = info));
  client.on("status", (s) => out.statuses.push(s));
  client.on("advertise", (list) => {
    for (const channel of list) {
      let schema;
      try {
        schema = JSON.parse(channel.schema);
      } catch (e) {
        fail(`the schema of ${channel.topic} (${channel.schemaName}) does not parse: ${e.message}`);
      }
      channels.set(channel.id, { ...channel, parsed: schema });
      out.channels[channel.topic] = { schemaName: channel.schemaName, encoding: channel.encoding, schemaEncoding: channel.schemaEncoding };
      subscriptions.set(client.subscribe(channel.id), channel.id);
    }
  });
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    const received = nowNs();
    const channel = channels.get(subscriptions.get(subscriptionId));
    const text = decoder.decode(data);
    let message;
    try {
      message = JSON.parse(text);
    } catch (e) {
      fail(`a message on ${channel.topic} does not parse: ${e.message}`);
    }
    const topic = channel.topic;
    const t = (out.topics[topic] ??= { count: 0, first_s: 0, last_s: 0, schema_ok: null });
    if (t.count === 0) {
      t.schema_ok = check(channel.parsed, message, topic) ?? true;
      t.first_s = Number(received) / 1e9;
    }
    ++t.count;
    t.last_s = Number(received) / 1e9;
    if (topic === "/tf") {
      const delay = Number(received - timestamp) / 1e6;
      tf.max_delay_ms = Math.max(tf.max_delay_ms, delay);
      tf.delays_ms.push([Number(received) / 1e9, delay]);
      if (tfLast !== null) tf.max_gap_ms = Math.max(tf.max_gap_ms, Number(received - tfLast) / 1e6);
      tfLast = received;
      tfByTime.set(timestamp, message);
    } else if (topic === "/joint_states") {
      jointsByTime.set(timestamp, message);
    } else if (topic === "/wrench") {
      out.wrench.push(message);
    } else if (topic === "/status") {
      out.status.push(message);
    } else if (topic === "/operator_force") {
      out.operator_force.push(message);
    } else if (topic === "/ee_reference") {
      out.ee_reference.push(message);
    } else if (topic === "/log") {
      out.log.push(message);
    } else if (topic === "/robot_description") {
      out.robot_description_bytes = message.data.length;
    }
    // Pairs of one state: two from the start, then up to four with the operator's target frame.
    if ((topic === "/tf" || topic === "/joint_states") && tfByTime.has(timestamp) && jointsByTime.has(timestamp)) {
      const pair = { joint_states: jointsByTime.get(timestamp), tf: tfByTime.get(timestamp) };
      const withTarget = pair.tf.transforms.some((t) => t.child_frame_id === "x_d");
      if (out.pairs.length < 2 || (withTarget && out.pairs.length < 6)) out.pairs.push(pair);
      tfByTime.delete(timestamp);
      jointsByTime.delete(timestamp);
    }
  });
  ws.on("error", (e) => fail(`${url}: ${e.message}`));
  ws.on("close", (code, reason) => {
    if (!done) fail(`${url} closed the connection: ${code} ${reason}`);
  });
  let done = false;
  setTimeout(() => {
    done = true;
    out.tf = tf;
    fs.writeFileSync(args.out, JSON.stringify(out));
    ws.close();
    process.exit(0);
  }, seconds * 1000);
}

function stall() {
  const { ws, client } = connect();
  let messages = 0;
  client.on("advertise", (list) => list.forEach((c) => client.subscribe(c.id)));
  client.on("message", () => ++messages);
  ws.on("error", (e) => fail(`${url}: ${e.message}`));
  const stallAfter = Number(args["stall-after"] ?? 1), stallFor = Number(args["stall-for"] ?? 5);
  const out = {};
  setTimeout(() => {
    out.before = messages;
    out.stall_start_s = Date.now() / 1e3;
    ws._socket.pause();
    setTimeout(() => {
      out.stall_end_s = Date.now() / 1e3;
      out.during = messages - out.before;
      ws._socket.resume();
      setTimeout(() => {
        out.after = messages - out.before - out.during;
        out.open = ws.readyState === WebSocket.OPEN;
        fs.writeFileSync(args.out, JSON.stringify(out));
        process.exit(0);
      }, 1500);
    }, stallFor * 1000);
  }, stallAfter * 1000);
}

// One bad client: sends `payload` once the server has advertised, and waits for a status.
function badClient(name, send) {
  return new Promise((resolve) => {
    const { ws, client } = connect();
    const result = { name, statuses: [], open_after: false, got_message_after: false };
    let advertised = null;
    client.on("advertise", (list) => {
      advertised = list;
      send(ws, client, list);
      // Then a good subscription on the same connection: the bad request did not break it.
      setTimeout(() => client.subscribe(list.find((c) => c.topic === "/tf").id), 300);
    });
    client.on("status", (s) => result.statuses.push(s));
    client.on("message", () => (result.got_message_after = true));
    ws.on("error", (e) => result.statuses.push({ level: -1, message: e.message }));
    // Resolved once the bridge has answered the close: its place is free for the crowd.
    ws.on("close", () => resolve(result));
    setTimeout(() => {
      result.open_after = ws.readyState === WebSocket.OPEN;
      result.advertised = advertised !== null;
      ws.close();
    }, 1500);
  });
}

async function bad() {
  const out = { cases: [], crowd: {} };
  out.cases.push(await badClient("malformed JSON", (ws) => ws.send("{\"op\": \"subscribe\", ")));
  out.cases.push(await badClient("unknown op", (ws) => ws.send(JSON.stringify({ op: "launchRocket" }))));
  out.cases.push(await badClient("unknown channel", (_, client) => client.subscribe(999999)));
  out.cases.push(await badClient("no op", (ws) => ws.send(JSON.stringify({ subscriptions: [] }))));
  out.cases.push(await badClient("binary data", (ws) => ws.send(Buffer.from([1, 0, 0, 0, 0]))));
  // No subprotocol: the HTTP upgrade is refused with a body that names the subprotocols.
  out.no_subprotocol = await new Promise((resolve) => {
    const ws = new WebSocket(url);
    ws.on("unexpected-response", (_, response) => {
      let body = "";
      response.on("data", (d) => (body += d));
      response.on("end", () => resolve({ status: response.statusCode, body }));
    });
    ws.on("open", () => resolve({ status: 101, body: "" }));
    ws.on("error", () => {});
  });
  // The other subprotocol name in use: served the same way.
  out.sdk_subprotocol = await new Promise((resolve) => {
    const ws = new WebSocket(url, ["foxglove.sdk.v1"]);
    let result = null;
    ws.on("message", (data) => {
      if (result !== null) return;
      result = { protocol: ws.protocol, first_op: JSON.parse(data.toString()).op };
      ws.close();
    });
    ws.on("close", () => resolve(result ?? { protocol: null, error: "closed before a message" }));
    ws.on("error", (e) => resolve({ protocol: null, error: e.message }));
  });
  // The crowd: --crowd connections at once.
  const n = Number(args.crowd ?? 100);
  const crowd = await new Promise((resolve) => {
    const results = [];
    for (let i = 0; i < n; ++i) {
      const { ws, client } = connect();
      const r = { served: false, refused: null, close: null };
      results.push(r);
      client.on("serverInfo", () => (r.served = true));
      client.on("status", (s) => (r.refused = s.message));
      ws.on("close", (code, reason) => (r.close = { code, reason: reason.toString() }));
      ws.on("error", (e) => (r.error = e.message));
      r.ws = ws;
    }
    setTimeout(() => {
      for (const r of results) {
        r.open = r.ws.readyState === WebSocket.OPEN;
        r.ws.close();
        delete r.ws;
      }
      resolve(results);
    }, 3000);
  });
  out.crowd.n = n;
  out.crowd.served = crowd.filter((r) => r.served && r.open).length;
  out.crowd.refused = crowd.filter((r) => r.refused !== null && r.close && r.close.code === 1013).length;
  out.crowd.unaccounted = crowd.filter((r) => !(r.served && r.open) && !(r.refused !== null && r.close && r.close.code === 1013)).slice(0, 3);
  out.crowd.refused_message = crowd.find((r) => r.refused !== null)?.refused ?? null;
  out.crowd.close_reason = crowd.find((r) => r.close && r.close.code === 1013)?.close.reason ?? null;
  fs.writeFileSync(args.out, JSON.stringify(out));
  process.exit(0);
}

if (!url || !args.out) fail("usage: bridge_client.js --url URL --out FILE --seconds S --mode watch|stall|bad");
if (mode === "watch") watch();
else if (mode === "stall") stall();
else if (mode === "bad") bad().catch((e) => fail(e.stack));
else fail(`unknown --mode ${mode}`);
