#include "network/torch_state_dict.h"

#include <Eigen/Core>
#include <cstring>
#include <deque>
#include <unordered_map>

#include "util/error.h"

namespace geodesc {
namespace {

// torch.save's magic number 0x1950a86a20f9469cfc6c, as LONG1 stores it
// (little-endian).
constexpr uint8_t kTorchSaveMagic[10] = {0x6c, 0xfc, 0x9c, 0x46, 0xf9, 0x20, 0x6a, 0xa8, 0x50, 0x19};
constexpr int64_t kProtocolVersion = 1001;

struct Value {
  enum Kind { kNone, kBool, kInt, kBigInt, kFloat, kString, kTuple, kList, kDict, kGlobal, kObject, kPersistent };
  Kind kind = kNone;
  int64_t i = 0;
  double f = 0;
  std::string s;              // string; a big integer's bytes; a global's "module.name"
  std::vector<Value*> items;  // tuple/list elements; dict keys and values interleaved;
                              // object: callable, arguments; persistent id: the id
};

// One pickle machine per file. Values live in an arena (no ownership cycles
// however the memo is used) for the whole parse.
class PickleReader {
 public:
  PickleReader(const uint8_t* data, size_t size, std::string name)
      : p_(data), end_(data + size), name_(std::move(name)) {}

  size_t remaining() const { return static_cast<size_t>(end_ - p_); }
  size_t offset(const uint8_t* base) const { return static_cast<size_t>(p_ - base); }
  const uint8_t* Take(size_t n) {
    Check(n <= remaining(), name_ +
                                ": truncated (a pickle or a storage runs "
                                "past the end of the file)");
    const uint8_t* at = p_;
    p_ += n;
    return at;
  }
  template <typename T>
  T Get() {
    T v;
    std::memcpy(&v, Take(sizeof(T)), sizeof(T));
    return v;
  }

  // Runs one pickle to its STOP and returns the value it leaves.
  const Value* Load() {
    std::vector<Value*> stack;
    std::vector<size_t> marks;
    std::unordered_map<uint32_t, Value*> memo;
    auto fail = [&](const std::string& what) { throw Error(name_ + ": malformed pickle (" + what + ")"); };
    auto pop = [&] {
      if (stack.empty() || (!marks.empty() && stack.size() <= marks.back())) fail("pop from an empty stack");
      Value* v = stack.back();
      stack.pop_back();
      return v;
    };
    auto top = [&]() -> Value* {
      if (stack.empty()) fail("empty stack");
      return stack.back();
    };
    auto pop_mark = [&] {
      if (marks.empty()) fail("no mark");
      const size_t m = marks.back();
      marks.pop_back();
      return m;
    };
    auto push = [&](Value* v) { stack.push_back(v); };
    auto fresh = [&](Value::Kind kind) {
      arena_.emplace_back();
      arena_.back().kind = kind;
      return &arena_.back();
    };
    auto integer = [&](int64_t v) {
      Value* x = fresh(Value::kInt);
      x->i = v;
      return x;
    };
    auto text = [&](size_t n) {
      Value* x = fresh(Value::kString);
      x->s.assign(reinterpret_cast<const char*>(Take(n)), n);
      return x;
    };
    auto tuple_of = [&](size_t from) {
      Value* t = fresh(Value::kTuple);
      t->items.assign(stack.begin() + static_cast<std::ptrdiff_t>(from), stack.end());
      stack.resize(from);
      return t;
    };
    auto memo_get = [&](uint32_t k) {
      auto it = memo.find(k);
      if (it == memo.end()) fail("memo entry " + std::to_string(k) + " not set");
      return it->second;
    };
    auto line = [&] {
      const uint8_t* nl = static_cast<const uint8_t*>(std::memchr(p_, '\n', remaining()));
      if (!nl) fail("unterminated GLOBAL");
      std::string s(reinterpret_cast<const char*>(p_), static_cast<size_t>(nl - p_));
      p_ = nl + 1;
      return s;
    };
    for (;;) {
      const uint8_t op = Get<uint8_t>();
      switch (op) {
        case 0x80:
          Take(1);
          break;   // PROTO
        case '.':  // STOP
          if (stack.size() != 1 || !marks.empty()) fail("STOP with " + std::to_string(stack.size()) + " values");
          return stack.back();
        case '(':
          marks.push_back(stack.size());
          break;
        case '}':
          push(fresh(Value::kDict));
          break;
        case ']':
          push(fresh(Value::kList));
          break;
        case ')':
          push(fresh(Value::kTuple));
          break;
        case 't':
          push(tuple_of(pop_mark()));
          break;
        case 0x85:
        case 0x86:
        case 0x87: {  // TUPLE1..3
          const size_t n = op - 0x84u;
          if (stack.size() < n || (!marks.empty() && stack.size() - n < marks.back())) fail("short tuple");
          push(tuple_of(stack.size() - n));
          break;
        }
        case 's': {  // SETITEM
          Value* v = pop();
          Value* k = pop();
          Value* d = top();
          if (d->kind != Value::kDict) fail("SETITEM on a non-dict");
          d->items.push_back(k);
          d->items.push_back(v);
          break;
        }
        case 'u':
        case 'e': {  // SETITEMS, APPENDS
          const size_t m = pop_mark();
          if (m == 0) fail("no container below the mark");
          Value* c = stack[m - 1];
          if (c->kind != (op == 'u' ? Value::kDict : Value::kList)) fail("SETITEMS/APPENDS on the wrong type");
          if (op == 'u' && (stack.size() - m) % 2 != 0) fail("odd SETITEMS");
          c->items.insert(c->items.end(), stack.begin() + static_cast<std::ptrdiff_t>(m), stack.end());
          stack.resize(m);
          break;
        }
        case 'a': {  // APPEND
          Value* v = pop();
          Value* l = top();
          if (l->kind != Value::kList) fail("APPEND on a non-list");
          l->items.push_back(v);
          break;
        }
        case 'q':
          memo[Get<uint8_t>()] = top();
          break;  // BINPUT
        case 'r':
          memo[Get<uint32_t>()] = top();
          break;  // LONG_BINPUT
        case 'h':
          push(memo_get(Get<uint8_t>()));
          break;  // BINGET
        case 'j':
          push(memo_get(Get<uint32_t>()));
          break;  // LONG_BINGET
        case 'J':
          push(integer(Get<int32_t>()));
          break;
        case 'K':
          push(integer(Get<uint8_t>()));
          break;
        case 'M':
          push(integer(Get<uint16_t>()));
          break;
        case 0x8a: {  // LONG1: little-endian two's complement
          const size_t n = Get<uint8_t>();
          const uint8_t* b = Take(n);
          if (n > 8) {
            Value* x = fresh(Value::kBigInt);
            x->s.assign(reinterpret_cast<const char*>(b), n);
            push(x);
          } else {
            uint64_t u = 0;
            for (size_t k = 0; k < n; ++k) u |= uint64_t{b[k]} << (8 * k);
            if (n > 0 && n < 8 && (b[n - 1] & 0x80)) u |= ~uint64_t{0} << (8 * n);  // sign-extend
            push(integer(static_cast<int64_t>(u)));
          }
          break;
        }
        case 'X':
        case 'T':
          push(text(Get<uint32_t>()));
          break;  // BINUNICODE, BINSTRING
        case 0x8c:
        case 'U':
          push(text(Get<uint8_t>()));
          break;  // SHORT_BINUNICODE, SHORT_BINSTRING
        case 'N':
          push(fresh(Value::kNone));
          break;
        case 0x88:
        case 0x89: {
          Value* b = fresh(Value::kBool);
          b->i = op == 0x88;
          push(b);
          break;
        }
        case 'G': {  // BINFLOAT, big-endian
          uint64_t u = 0;
          const uint8_t* b = Take(8);
          for (int k = 0; k < 8; ++k) u = (u << 8) | b[k];
          Value* x = fresh(Value::kFloat);
          std::memcpy(&x->f, &u, 8);
          push(x);
          break;
        }
        case 'c': {  // GLOBAL module\nname\n
          Value* g = fresh(Value::kGlobal);
          g->s = line();
          g->s += "." + line();
          push(g);
          break;
        }
        case 'R': {  // REDUCE
          Value* args = pop();
          Value* fn = pop();
          if (args->kind != Value::kTuple || fn->kind != Value::kGlobal) fail("REDUCE without a callable and a tuple");
          if (fn->s == "collections.OrderedDict" && args->items.empty()) {
            push(fresh(Value::kDict));
          } else if (fn->s == "collections.OrderedDict" && args->items.size() == 1 &&
                     (args->items[0]->kind == Value::kList || args->items[0]->kind == Value::kTuple)) {
            // OrderedDict([[key, value], ...]), as older PyTorch pickled one.
            Value* d = fresh(Value::kDict);
            for (Value* pair : args->items[0]->items) {
              if ((pair->kind != Value::kList && pair->kind != Value::kTuple) || pair->items.size() != 2)
                fail("OrderedDict from something other than key-value pairs");
              d->items.push_back(pair->items[0]);
              d->items.push_back(pair->items[1]);
            }
            push(d);
          } else {
            Value* o = fresh(Value::kObject);
            o->items = {fn, args};
            push(o);
          }
          break;
        }
        case 'b':
          pop();
          top();
          break;     // BUILD: the state (an OrderedDict's _metadata) is not needed
        case 'Q': {  // BINPERSID
          Value* p = fresh(Value::kPersistent);
          p->items = {pop()};
          push(p);
          break;
        }
        case '0':
          pop();
          break;  // POP
        case '2':
          push(top());
          break;  // DUP
        default: {
          char hex[8];
          std::snprintf(hex, sizeof(hex), "0x%02x", op);
          fail(std::string("opcode ") + hex + " is not one torch.save writes");
        }
      }
      if (stack.size() > (size_t{1} << 20)) fail("stack too deep");
    }
  }

 private:
  const uint8_t* p_;
  const uint8_t* end_;
  std::string name_;
  std::deque<Value> arena_;
};

// Bytes per element of the storage types torch.save names; 0: unknown.
size_t ElementSize(const std::string& type) {
  static const std::map<std::string, size_t> sizes = {
      {"torch.FloatStorage", 4}, {"torch.DoubleStorage", 8}, {"torch.HalfStorage", 2},  {"torch.BFloat16Storage", 2},
      {"torch.LongStorage", 8},  {"torch.IntStorage", 4},    {"torch.ShortStorage", 2}, {"torch.CharStorage", 1},
      {"torch.ByteStorage", 1},  {"torch.BoolStorage", 1}};
  auto it = sizes.find(type);
  return it == sizes.end() ? 0 : it->second;
}

struct TensorRecord {
  std::string storage_key, storage_type;
  int64_t storage_size = 0, offset = 0;
  std::vector<int64_t> shape, stride;
};

std::vector<int64_t> Integers(const Value* t, const std::string& what, const std::string& name) {
  Check(t->kind == Value::kTuple, name + ": " + what + " is not a tuple");
  std::vector<int64_t> out;
  for (const Value* v : t->items) {
    Check(v->kind == Value::kInt, name + ": " + what + " holds a non-integer");
    out.push_back(v->i);
  }
  return out;
}

TensorRecord TensorOf(const std::string& key, const Value* v, const std::string& name) {
  const std::string where = name + ": '" + key + "'";
  Check(v->kind == Value::kObject, where + " is not a tensor");
  const std::string& fn = v->items[0]->s;
  Check(fn == "torch._utils._rebuild_tensor_v2" || fn == "torch._utils._rebuild_tensor",
        where + " is built by " + fn + ", not a plain tensor");
  const std::vector<Value*>& args = v->items[1]->items;
  Check(args.size() >= 4, where + ": too few tensor arguments");
  Check(args[0]->kind == Value::kPersistent && args[0]->items[0]->kind == Value::kTuple,
        where + ": no storage reference");
  const std::vector<Value*>& pid = args[0]->items[0]->items;
  Check(pid.size() >= 5 && pid[0]->kind == Value::kString && pid[0]->s == "storage" && pid[1]->kind == Value::kGlobal &&
            pid[2]->kind == Value::kString && pid[4]->kind == Value::kInt,
        where + ": malformed storage reference");
  Check(pid.size() < 6 || pid[5]->kind == Value::kNone, where + ": storage views are not supported");
  TensorRecord r;
  r.storage_type = pid[1]->s;
  r.storage_key = pid[2]->s;
  r.storage_size = pid[4]->i;
  Check(args[1]->kind == Value::kInt, where + ": offset is not an integer");
  r.offset = args[1]->i;
  r.shape = Integers(args[2], "'" + key + "' shape", name);
  r.stride = Integers(args[3], "'" + key + "' stride", name);
  Check(r.shape.size() == r.stride.size() && r.shape.size() <= 8, where + ": shape and stride disagree");
  return r;
}

}  // namespace

bool IsLegacyTorchFile(const uint8_t* data, size_t size) {
  // PROTO 2, LONG1 of 10 bytes, the magic.
  return size >= 14 && data[0] == 0x80 && data[1] == 2 && data[2] == 0x8a && data[3] == 10 &&
         std::memcmp(data + 4, kTorchSaveMagic, 10) == 0;
}

StateDict ParseLegacyTorchStateDict(const uint8_t* data, size_t size, const std::string& name) {
  Check(IsLegacyTorchFile(data, size), name + ": not a legacy torch.save file (no magic number)");
  PickleReader r(data, size, name);
  r.Load();  // the magic number, checked above
  const Value* protocol = r.Load();
  Check(protocol->kind == Value::kInt && protocol->i == kProtocolVersion,
        name + ": torch.save protocol version is not 1001");
  const Value* info = r.Load();
  Check(info->kind == Value::kDict, name + ": no system information");
  for (size_t k = 0; k + 1 < info->items.size(); k += 2)
    if (info->items[k]->s == "little_endian")
      Check(info->items[k + 1]->kind == Value::kBool && info->items[k + 1]->i == 1,
            name + ": saved on a big-endian machine");
  const Value* dict = r.Load();
  Check(dict->kind == Value::kDict, name + ": the saved object is not a state dict (a dictionary of tensors)");
  // A training checkpoint wraps the state dict with its bookkeeping, e.g.
  // {"epoch": 20, "state_dict": {...}} (the published AffNet and OriNet).
  for (size_t k = 0; k + 1 < dict->items.size(); k += 2) {
    if (dict->items[k]->kind == Value::kString && dict->items[k]->s == "state_dict" &&
        dict->items[k + 1]->kind == Value::kDict) {
      dict = dict->items[k + 1];
      break;
    }
  }
  std::vector<std::pair<std::string, TensorRecord>> tensors;
  std::map<std::string, std::string> storage_types;
  for (size_t k = 0; k + 1 < dict->items.size(); k += 2) {
    Check(dict->items[k]->kind == Value::kString, name + ": a state dict key is not a string");
    tensors.emplace_back(dict->items[k]->s, TensorOf(dict->items[k]->s, dict->items[k + 1], name));
    storage_types[tensors.back().second.storage_key] = tensors.back().second.storage_type;
  }
  const Value* keys = r.Load();
  Check(keys->kind == Value::kList, name + ": no storage key list");
  // The storages follow in the key list's order: an element count, then the
  // data.
  std::map<std::string, std::pair<const uint8_t*, int64_t>> storages;
  for (const Value* key : keys->items) {
    Check(key->kind == Value::kString, name + ": a storage key is not a string");
    auto type = storage_types.find(key->s);
    Check(type != storage_types.end(), name + ": storage " + key->s + " belongs to no tensor");
    const size_t element = ElementSize(type->second);
    Check(element > 0, name + ": unknown storage type " + type->second);
    const int64_t count = r.Get<int64_t>();
    Check(count >= 0 && static_cast<uint64_t>(count) <= r.remaining() / element,
          name + ": storage " + key->s + " runs past the end of the file");
    storages[key->s] = {r.Take(static_cast<size_t>(count) * element), count};
  }
  Check(r.remaining() == 0, name + ": " + std::to_string(r.remaining()) + " bytes after the last storage");
  StateDict out;
  for (const auto& [key, t] : tensors) {
    auto s = storages.find(t.storage_key);
    Check(s != storages.end(), name + ": '" + key + "': its storage is missing");
    Check(s->second.second == t.storage_size, name + ": '" + key + "': storage size disagrees with its data");
    // Only float tensors are returned (others, e.g. BatchNorm's
    // num_batches_tracked, are left out).
    if (t.storage_type != "torch.FloatStorage" && t.storage_type != "torch.DoubleStorage" &&
        t.storage_type != "torch.HalfStorage")
      continue;
    // Within its storage, and no more elements than the storage holds (a
    // state dict's tensors do not overlap themselves): this bounds what a
    // small malformed file can make us allocate.
    Check(t.offset >= 0 && t.offset <= t.storage_size, name + ": '" + key + "': offset past its storage");
    int64_t numel = 1, last = t.offset;
    for (size_t d = 0; d < t.shape.size(); ++d) {
      Check(
          t.shape[d] >= 0 && t.stride[d] >= 0 && t.shape[d] <= (int64_t{1} << 31) && t.stride[d] <= (int64_t{1} << 31),
          name + ": '" + key + "': bad shape or stride");
      Check(t.shape[d] == 0 || numel <= t.storage_size / t.shape[d],
            name + ": '" + key + "': more elements than its storage holds");
      numel *= t.shape[d];
      if (t.shape[d] > 0) last += (t.shape[d] - 1) * t.stride[d];
      Check(numel == 0 || last < t.storage_size, name + ": '" + key + "': reaches past its storage");
    }
    Check(numel == 0 || last < t.storage_size, name + ": '" + key + "': reaches past its storage");
    StateDictTensor& out_t = out[key];
    out_t.shape = t.shape;
    out_t.values.resize(static_cast<size_t>(numel));
    std::vector<int64_t> index(t.shape.size(), 0);
    const size_t element = ElementSize(t.storage_type);
    for (int64_t n = 0; n < numel; ++n) {
      int64_t at = t.offset;
      for (size_t d = 0; d < index.size(); ++d) at += index[d] * t.stride[d];
      const uint8_t* p = s->second.first + static_cast<size_t>(at) * element;
      if (element == 4) {
        std::memcpy(&out_t.values[static_cast<size_t>(n)], p, 4);
      } else if (element == 2) {  // HalfStorage (BFloat16Storage was left out above)
        uint16_t bits;
        std::memcpy(&bits, p, 2);
        out_t.values[static_cast<size_t>(n)] = static_cast<float>(Eigen::numext::bit_cast<Eigen::half>(bits));
      } else {
        double v;
        std::memcpy(&v, p, 8);
        out_t.values[static_cast<size_t>(n)] = static_cast<float>(v);
      }
      for (size_t d = index.size(); d-- > 0;) {  // row-major increment
        if (++index[d] < t.shape[d]) break;
        index[d] = 0;
      }
    }
  }
  return out;
}

namespace {

// The opcodes LegacyTorchStateDictBytes writes.
class PickleWriter {
 public:
  std::vector<uint8_t> bytes;
  void Op(uint8_t op) { bytes.push_back(op); }
  void Raw(const void* p, size_t n) {
    const uint8_t* b = static_cast<const uint8_t*>(p);
    bytes.insert(bytes.end(), b, b + n);
  }
  void Proto() {
    Op(0x80);
    Op(2);
  }
  void Int(int32_t v) {
    Op('J');
    Raw(&v, 4);
  }
  void Str(const std::string& s) {
    Op('X');
    const uint32_t n = static_cast<uint32_t>(s.size());
    Raw(&n, 4);
    Raw(s.data(), s.size());
  }
  void Global(const std::string& module, const std::string& name) {
    Op('c');
    Raw(module.data(), module.size());
    Op('\n');
    Raw(name.data(), name.size());
    Op('\n');
  }
  void Ints(const std::vector<int64_t>& v) {
    Op('(');
    for (int64_t x : v) Int(static_cast<int32_t>(x));
    Op('t');
  }
};

}  // namespace

std::vector<uint8_t> LegacyTorchStateDictBytes(const StateDict& tensors, bool half) {
  PickleWriter w;
  w.Proto();
  w.Op(0x8a);
  w.Op(10);
  w.Raw(kTorchSaveMagic, 10);
  w.Op('.');
  w.Proto();
  w.Int(static_cast<int32_t>(kProtocolVersion));
  w.Op('.');
  w.Proto();
  w.Op('}');
  w.Op('(');
  w.Str("protocol_version");
  w.Int(static_cast<int32_t>(kProtocolVersion));
  w.Str("little_endian");
  w.Op(0x88);
  w.Op('u');
  w.Op('.');
  w.Proto();
  w.Global("collections", "OrderedDict");
  w.Op(')');
  w.Op('R');
  w.Op('(');
  int key = 0;
  for (const auto& [name, t] : tensors) {
    w.Str(name);
    w.Global("torch._utils", "_rebuild_tensor_v2");
    w.Op('(');
    w.Op('(');
    w.Str("storage");
    w.Global("torch", half ? "HalfStorage" : "FloatStorage");
    w.Str(std::to_string(key++));
    w.Str("cpu");
    w.Int(static_cast<int32_t>(t.values.size()));
    w.Op('N');
    w.Op('t');
    w.Op('Q');
    w.Int(0);
    w.Ints(t.shape);
    std::vector<int64_t> stride(t.shape.size(), 1);
    for (size_t d = t.shape.size(); d-- > 1;) stride[d - 1] = stride[d] * t.shape[d];
    w.Ints(stride);
    w.Op(0x89);
    w.Global("collections", "OrderedDict");
    w.Op(')');
    w.Op('R');
    w.Op('t');
    w.Op('R');
  }
  w.Op('u');
  w.Op('.');
  w.Proto();
  w.Op(']');
  w.Op('(');
  for (int k = 0; k < key; ++k) w.Str(std::to_string(k));
  w.Op('e');
  w.Op('.');
  for (const auto& [name, t] : tensors) {
    const int64_t n = static_cast<int64_t>(t.values.size());
    w.Raw(&n, 8);
    if (!half) {
      w.Raw(t.values.data(), t.values.size() * 4);
      continue;
    }
    for (float v : t.values) {
      const uint16_t bits = Eigen::numext::bit_cast<uint16_t>(Eigen::half(v));
      w.Raw(&bits, 2);
    }
  }
  return w.bytes;
}

}  // namespace geodesc
